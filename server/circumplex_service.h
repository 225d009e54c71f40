// CircumplexService: the circumplex.v1.StylizerService service on gRPC's callback
// (reactor) API.
//
// The service itself is stateless apart from its configuration and the
// model snapshot: each call copies the current shared_ptr<const
// LoadedModel> when it starts and keeps it to the end, so swapping in a new
// bundle (SetModel) is one atomic store and never disturbs calls in flight.
// Until a model is set, every RPC answers UNAVAILABLE. The streaming RPCs
// get one reactor each (analyze_reactor.h, stylize_reactor.h); none of them
// runs engine work on a gRPC thread.
//
// With a bearer token configured (bearer_auth.h) every method checks it
// first and answers UNAUTHENTICATED without reading a message; the health
// and reflection services are not this class and stay open.
#ifndef CIRCUMPLEX_SERVER_CIRCUMPLEX_SERVICE_H_
#define CIRCUMPLEX_SERVER_CIRCUMPLEX_SERVICE_H_

#include <memory>

#include <grpcpp/grpcpp.h>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "server/call_env.h"
#include "server/idle_watchdog.h"
#include "server/metrics.h"
#include "server/work_pool.h"

namespace circumplex::server {

class CircumplexService final : public pb::StylizerService::CallbackService {
 public:
  // `pool` (and `metrics`, which may be null) must outlive the service and
  // every call it started.
  CircumplexService(ServiceOptions options, WorkPool* pool, InflightBudget* budget,
                    Metrics* metrics = nullptr);

  void SetModel(std::shared_ptr<const LoadedModel> model);
  std::shared_ptr<const LoadedModel> model() const;
  const ServiceOptions& options() const { return options_; }

  grpc::ServerReadReactor<pb::AnalyzeEmotionRequest>* AnalyzeEmotion(
      grpc::CallbackServerContext* context, pb::AnalyzeEmotionResponse* reply) override;
  grpc::ServerBidiReactor<pb::StylizeRequest, pb::StylizeResponse>* Stylize(
      grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* GetModelInfo(grpc::CallbackServerContext* context,
                                         const pb::GetModelInfoRequest* request,
                                         pb::GetModelInfoResponse* reply) override;

 private:
  CallEnv Env();

  const ServiceOptions options_;
  WorkPool* const pool_;
  InflightBudget* const budget_;
  Metrics* const metrics_;
  IdleWatchdog watchdog_;
  // Read and written with std::atomic_load/store (C++17's atomic shared_ptr).
  std::shared_ptr<const LoadedModel> model_;
};

// The limits a client may rely on, as GetModelInfo reports them.
void LimitsToProto(const ServiceOptions& options, const WorkPool& pool,
                   const InflightBudget& budget, pb::ServerLimits* out);

// "circumplex-server <project version>".
const char* ServerVersion();

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_CIRCUMPLEX_SERVICE_H_
