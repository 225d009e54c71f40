#include "server/server.h"

#include <algorithm>
#include <cstdio>
#include <thread>
#include <utility>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "engine/common/allocator_tuning.h"
#include "engine/model/bundle.h"
#include "engine/model/manifest.h"
#include "server/request_log.h"

namespace circumplex::server {

const std::string& ServiceName() {
  static const std::string name = pb::StylizerService::service_full_name();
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
  if (stream_idle_timeout_ms < 0) {
    return InvalidArgumentError("stream idle timeout must be >= 0 ms (0: none)");
  }
  if (idle_trim_ms < 0) return InvalidArgumentError("idle trim must be >= 0 ms (0: never)");
  if (max_concurrent_streams < 1) {
    return InvalidArgumentError("max concurrent streams per connection must be >= 1");
  }
  if (max_inflight_bytes < 0) {
    return InvalidArgumentError("max in-flight bytes must be >= 0 (0: derived from memory)");
  }
  if (!(max_client_share > 0.0 && max_client_share <= 1.0)) {
    return InvalidArgumentError("max client share must be in (0, 1]");
  }
  if (metrics_port < -1 || metrics_port > 65535) {
    return InvalidArgumentError("metrics port must be -1 (off) or in [0, 65535]");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(tls.Validate());
  return limits.Validate();
}

Result<std::unique_ptr<Server>> Server::BuildAndStart(const Options& options) {
  CIRCUMPLEX_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<Server> server(new Server(options));
  const int workers = options.workers > 0
                          ? options.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  server->pool_ = std::make_unique<WorkPool>(workers, options.queue_length);
  std::string budget_source = "--max-inflight-bytes";
  InflightBudget::Options budget;
  budget.max_bytes = options.max_inflight_bytes > 0 ? options.max_inflight_bytes
                                                    : DefaultInflightBudget(&budget_source);
  budget.max_client_share = options.max_client_share;
  budget.max_calls = workers + options.queue_length;
  server->budget_ = std::make_unique<InflightBudget>(budget);
  ServiceOptions service_options;
  service_options.limits = options.limits;
  // A BVH text must fit in one message with its header.
  service_options.limits.max_bvh_text_bytes =
      std::min(options.limits.max_bvh_text_bytes, options.max_message_bytes);
  service_options.max_message_bytes = options.max_message_bytes;
  service_options.default_deadline_ms = options.default_deadline_ms;
  service_options.stream_idle_timeout_ms = options.stream_idle_timeout_ms;
  service_options.auth_token = options.auth_token;
  server->service_ = std::make_unique<CircumplexService>(service_options, server->pool_.get(),
                                                         server->budget_.get(), &server->metrics_);
  Result<std::shared_ptr<grpc::ServerCredentials>> credentials = MakeServerCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.listen_address, *credentials, &server->port_);
  builder.RegisterService(server->service_.get());
  builder.SetMaxReceiveMessageSize(static_cast<int>(options.max_message_bytes));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, options.max_concurrent_streams);
  // gRPC sets SO_REUSEPORT by default on Linux, so a second server (an old
  // one still running, say) could bind the same port and silently take
  // half the connections; refuse instead.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    server->server_.reset();
    return Status(StatusCode::kUnavailable,
                  "cannot listen on " + options.listen_address +
                      (options.tls.enabled()
                           ? " (address in use or invalid, or the TLS certificate and key are "
                             "not a valid PEM pair)"
                           : " (address in use or invalid)"));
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
  fields["max_inflight_bytes"] = budget.max_bytes;
  fields["max_inflight_bytes_from"] = budget_source;
  fields["max_client_share"] = options.max_client_share;
  fields["max_frames"] = options.limits.max_frames;
  fields["max_joints"] = options.limits.max_joints;
  fields["max_values"] = options.limits.max_values;
  fields["max_clip_seconds"] = options.limits.max_clip_seconds;
  fields["max_message_bytes"] = options.max_message_bytes;
  fields["default_deadline_ms"] = options.default_deadline_ms;
  fields["stream_idle_timeout_ms"] = options.stream_idle_timeout_ms;
  fields["max_concurrent_streams"] = options.max_concurrent_streams;
  fields["idle_trim_ms"] = options.idle_trim_ms;
  fields["tls"] = !options.tls.enabled()               ? "off"
                  : options.tls.client_ca_file.empty() ? "tls"
                                                       : "mtls";
  fields["auth"] = options.auth_token.empty() ? "off" : "bearer";
  if (options.metrics_port >= 0) {
    auto http = MetricsHttpServer::Start(
        options.metrics_host, options.metrics_port,
        [s = server.get()] { return s->metrics_.Render(s->pool_.get(), s->budget_.get()); });
    if (!http.ok()) {
      server->Shutdown();
      return http.status();
    }
    server->metrics_http_ = std::move(http).value();
    fields["metrics_port"] = server->metrics_http_->port();
  }
  if (!options.auth_token.empty() && !options.tls.enabled()) {
    nlohmann::ordered_json warning;
    warning["message"] = "a bearer token over plaintext can be read on the network; use TLS";
    LogEvent(spdlog::level::warn, "insecure_auth", warning);
  }
  if (options.idle_trim_ms > 0) {
    WorkPool* pool = server->pool_.get();
    server->trimmer_ = std::make_unique<IdleMemoryTrimmer>(
        std::chrono::milliseconds(options.idle_trim_ms),
        [pool] {
          return IdleMemoryTrimmer::Activity{pool->pending(), pool->completed(), HeapBytesInUse()};
        },
        [] { ReleaseFreeMemory(); });
  }
  LogEvent(spdlog::level::info, "startup", fields);
  return server;
}

Status Server::LoadBundle(const std::string& path) {
  const auto start = std::chrono::steady_clock::now();
  Result<std::string> bytes = ReadBundleBytes(path);
  if (!bytes.ok()) return bytes.status();
  Result<std::shared_ptr<const Model>> model = ParseBundle(*bytes, path);
  if (!model.ok()) return model.status();
  BundleInfo info;
  info.format_version = kBundleFormatVersion;
  info.hash = FormatHash(Fnv1a64(*bytes));
  info.bytes = static_cast<int64_t>(bytes->size());
  metrics_.SetBundle(path, info.hash, info.format_version, MillisecondsSince(start) / 1000.0);
  SetModel(std::move(model).value(), info);
  return Status::Ok();
}

Status Server::ReloadBundle() {
  std::lock_guard<std::mutex> lock(reload_mu_);
  const auto start = std::chrono::steady_clock::now();
  const Status status = LoadBundle(options_.bundle_path);
  metrics_.CountReload(status.ok());
  nlohmann::ordered_json fields;
  fields["bundle"] = options_.bundle_path;
  fields["result"] = status.ok() ? "ok" : "refused";
  if (const auto m = service_->model()) fields["serving_hash"] = m->bundle.hash;
  char ms[32];
  std::snprintf(ms, sizeof(ms), "%.3f", MillisecondsSince(start));
  fields["duration_ms"] = nlohmann::ordered_json::parse(ms);
  if (!status.ok()) fields["error"] = status.ToString();
  LogEvent(status.ok() ? spdlog::level::info : spdlog::level::err, "reload", fields);
  return status;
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
  // NOT_SERVING first, so probes and balancers stop sending here.
  server_->GetHealthCheckService()->Shutdown();
  server_->Shutdown(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(options_.shutdown_grace_ms));
  server_->Wait();
  if (metrics_http_ != nullptr) metrics_http_->Stop();
}

void Server::Wait() {
  if (server_ != nullptr) server_->Wait();
}

Server::~Server() { Shutdown(); }

}  // namespace circumplex::server
