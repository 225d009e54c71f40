#include "server/circumplex_service.h"

#include <chrono>
#include <utility>

#include "server/analyze_reactor.h"
#include "server/bearer_auth.h"
#include "server/refused_call.h"
#include "server/request_id.h"
#include "server/request_log.h"
#include "server/status.h"
#include "server/stylize_reactor.h"

#ifndef CIRCUMPLEX_VERSION
#define CIRCUMPLEX_VERSION "dev"
#endif

namespace circumplex::server {

const char* ServerVersion() { return "circumplex-server " CIRCUMPLEX_VERSION; }

CircumplexService::CircumplexService(ServiceOptions options, WorkPool* pool, InflightBudget* budget,
                                     Metrics* metrics)
    : options_(std::move(options)),
      pool_(pool),
      budget_(budget),
      metrics_(metrics),
      watchdog_(std::chrono::milliseconds(options_.stream_idle_timeout_ms)) {}

void CircumplexService::SetModel(std::shared_ptr<const LoadedModel> model) {
  std::atomic_store(&model_, std::move(model));
}

std::shared_ptr<const LoadedModel> CircumplexService::model() const {
  return std::atomic_load(&model_);
}

CallEnv CircumplexService::Env() {
  return CallEnv{&options_, pool_, budget_, model(), &watchdog_, metrics_};
}

grpc::ServerReadReactor<pb::AnalyzeEmotionRequest>* CircumplexService::AnalyzeEmotion(
    grpc::CallbackServerContext* context, pb::AnalyzeEmotionResponse* reply) {
  grpc::Status auth = CheckBearerToken(context->client_metadata(), options_.auth_token);
  if (!auth.ok()) {
    return new RefusedCall<grpc::ServerReadReactor<pb::AnalyzeEmotionRequest>>(
        context, "AnalyzeEmotion", std::move(auth), Env());
  }
  return new AnalyzeReactor(context, reply, Env());
}

grpc::ServerBidiReactor<pb::StylizeRequest, pb::StylizeResponse>* CircumplexService::Stylize(
    grpc::CallbackServerContext* context) {
  grpc::Status auth = CheckBearerToken(context->client_metadata(), options_.auth_token);
  if (!auth.ok()) {
    return new RefusedCall<grpc::ServerBidiReactor<pb::StylizeRequest, pb::StylizeResponse>>(
        context, "Stylize", std::move(auth), Env());
  }
  return new StylizeReactor(context, Env());
}

void LimitsToProto(const ServiceOptions& options, const WorkPool& pool,
                   const InflightBudget& budget, pb::ServerLimits* out) {
  out->set_max_frames(options.limits.max_frames);
  out->set_max_joints(options.limits.max_joints);
  out->set_max_message_bytes(static_cast<int64_t>(options.max_message_bytes));
  out->set_max_clip_seconds(options.limits.max_clip_seconds);
  out->set_workers(pool.num_threads());
  out->set_queue_length(pool.queue_length());
  out->set_default_deadline_ms(options.default_deadline_ms);
  out->set_max_values(options.limits.max_values);
  out->set_max_bvh_text_bytes(static_cast<int64_t>(options.limits.max_bvh_text_bytes));
  out->set_max_inflight_bytes(budget.max_bytes());
  out->set_max_client_share(budget.max_client_share());
}

grpc::ServerUnaryReactor* CircumplexService::GetModelInfo(
    grpc::CallbackServerContext* context, const pb::GetModelInfoRequest* /*request*/,
    pb::GetModelInfoResponse* reply) {
  // Cheap and bounded: answered on the callback thread.
  const auto start = std::chrono::steady_clock::now();
  RequestRecord record;
  record.id = RequestIdFor(context->client_metadata());
  record.peer = context->peer();
  record.method = "GetModelInfo";
  const std::shared_ptr<const LoadedModel> loaded = model();
  grpc::Status status = CheckBearerToken(context->client_metadata(), options_.auth_token);
  if (!status.ok()) {
    // refused before anything is read
  } else if (loaded == nullptr) {
    status = ToGrpcStatus(ModelLoadingError());
  } else {
    ModelInfoToProto(*loaded->model, loaded->bundle, reply);
    LimitsToProto(options_, *pool_, *budget_, reply->mutable_limits());
    reply->set_server_version(ServerVersion());
  }
  record.code = status.error_code();
  record.message = status.error_message();
  record.duration_ms = MillisecondsSince(start);
  ReportCall(CallEnv{&options_, pool_, budget_, nullptr, nullptr, metrics_}, record);
  AddRequestIdTrailers(context, record.id);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

}  // namespace circumplex::server
