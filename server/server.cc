#include "server/server.h"

#include <algorithm>
#include <thread>
#include <utility>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "engine/model/bundle.h"
#include "engine/model/manifest.h"
#include "server/request_log.h"

namespace circumplex::server {

const std::string& ServiceName() {
  static const std::string name = pb::Stylizer::service_full_name();
  return name;
}

Status Server::Options::Validate() const {
  if (listen_address.empty()) return InvalidArgumentError("listen address is empty");
  if (workers < 0 || workers > 1024) return InvalidArgumentError("workers must be in [0, 1024]");
  if (queue_length < 0 || queue_length > 100'000) {
    return InvalidArgumentError("queue length must be in [0, 100000]");
  }
  if (max_message_bytes < 1024 || max_message_bytes > (size_t{1} << 30)) {
    return InvalidArgumentError("max message bytes must be in [1024, 1 GiB]");
  }
  if (default_deadline_ms < 1) return InvalidArgumentError("default deadline must be >= 1 ms");
  if (shutdown_grace_ms < 0) return InvalidArgumentError("shutdown grace must be >= 0 ms");
  return limits.Validate();
}

Result<std::unique_ptr<Server>> Server::BuildAndStart(const Options& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<Server> server(new Server(options));
  const int workers = options.workers > 0
                          ? options.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  server->pool_ = std::make_unique<WorkPool>(workers, options.queue_length);
  ServiceOptions service_options;
  service_options.limits = options.limits;
  // A BVH text must fit in one message with its header.
  service_options.limits.max_bvh_text_bytes =
      std::min(options.limits.max_bvh_text_bytes, options.max_message_bytes);
  service_options.max_message_bytes = options.max_message_bytes;
  service_options.default_deadline_ms = options.default_deadline_ms;
  server->service_ = std::make_unique<CircumplexService>(service_options, server->pool_.get());

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.listen_address, grpc::InsecureServerCredentials(),
                           &server->port_);
  builder.RegisterService(server->service_.get());
  builder.SetMaxReceiveMessageSize(static_cast<int>(options.max_message_bytes));
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    server->server_.reset();
    return Status(StatusCode::kUnavailable,
                  "cannot listen on " + options.listen_address + " (address in use or invalid)");
  }
  grpc::HealthCheckServiceInterface* health = server->server_->GetHealthCheckService();
  health->SetServingStatus(false);
  health->SetServingStatus(ServiceName(), false);
  if (!options.start_without_model) {
    const Status loaded = server->LoadBundle(options.bundle_path);
    if (!loaded.ok()) {
      server->Shutdown();
      return loaded;
    }
  }
  nlohmann::ordered_json fields;
  fields["version"] = ServerVersion();
  fields["listen"] = options.listen_address;
  fields["port"] = server->port_;
  fields["bundle"] = options.start_without_model ? "" : options.bundle_path;
  if (const auto m = server->service_->model()) fields["bundle_hash"] = m->bundle.hash;
  fields["workers"] = workers;
  fields["queue_length"] = options.queue_length;
  fields["max_frames"] = options.limits.max_frames;
  fields["max_joints"] = options.limits.max_joints;
  fields["max_values"] = options.limits.max_values;
  fields["max_clip_seconds"] = options.limits.max_clip_seconds;
  fields["max_message_bytes"] = options.max_message_bytes;
  fields["default_deadline_ms"] = options.default_deadline_ms;
  LogEvent(spdlog::level::info, "startup", fields);
  return server;
}

Status Server::LoadBundle(const std::string& path) {
  Result<std::string> bytes = ReadBundleBytes(path);
  if (!bytes.ok()) return bytes.status();
  Result<std::shared_ptr<const Model>> model = ParseBundle(*bytes, path);
  if (!model.ok()) return model.status();
  BundleInfo info;
  info.format_version = kBundleFormatVersion;
  info.hash = FormatHash(Fnv1a64(*bytes));
  info.bytes = static_cast<int64_t>(bytes->size());
  SetModel(std::move(model).value(), info);
  return Status::Ok();
}

void Server::SetModel(std::shared_ptr<const Model> model, BundleInfo bundle) {
  auto loaded = std::make_shared<LoadedModel>();
  loaded->model = std::move(model);
  loaded->bundle = std::move(bundle);
  service_->SetModel(std::move(loaded));
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus(ServiceName(), true);
}

void Server::Shutdown() {
  if (shut_down_ || server_ == nullptr) return;
  shut_down_ = true;
  server_->GetHealthCheckService()->Shutdown();
  server_->Shutdown(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(options_.shutdown_grace_ms));
  server_->Wait();
}

void Server::Wait() {
  if (server_ != nullptr) server_->Wait();
}

Server::~Server() { Shutdown(); }

}  // namespace circumplex::server
