// InflightBudget: a byte budget for the clip data that calls hold, across
// uploads being received, calls queued and calls running, and each client's
// share of it.
//
// The work pool bounds how many calls hold a clip; this bounds how much
// memory they hold together, so a handful of valid but large uploads cannot
// push the process into swap. A call claims its bytes when its header says
// how big the clip is (frames x channels, before any frame arrives) and
// gives them back when the call ends. A claim that would pass the budget, or
// the client's share of it or of the pool's places, is refused at once
// (RESOURCE_EXHAUSTED, retryable); health and small calls keep working.
//
// What a call is charged is an estimate of its resident memory, not the
// decoded size alone: ChargedBytes multiplies the channel values by the
// resident bytes per value measured for each method (bench/memory_bench.cc).
#ifndef CIRCUMPLEX_SERVER_INFLIGHT_BUDGET_H_
#define CIRCUMPLEX_SERVER_INFLIGHT_BUDGET_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "engine/common/status.h"

namespace circumplex::server {

// Resident bytes per channel value of a call at its peak, measured with
// bench/memory_bench.cc on a 20,000-frame Bandai-Namco clip (30 Hz, 132
// channels; 120 Hz clips cost less, being analysed at 30 Hz), rounded up.
// The engine's share has since fallen (5 bytes per value for Analyze, 20
// for an edit that keeps the tempo and 28 for one that slows the clip and
// redoes its first pass, plus the decoded clip's own 9: the analyses read
// the clip a span of windows at a time); the constants keep the margin for
// skeletons with fewer channels per frame, whose per-frame analysis buffers
// (the body track, the per-frame series) weigh more per value, and for a
// slower edit, whose output has more frames than its input.
inline constexpr int64_t kAnalyzeBytesPerValue = 56;
inline constexpr int64_t kStylizeBytesPerValue = 128;
// Charged to every call besides its values: messages, reports, small clips.
inline constexpr int64_t kBytesPerCall = int64_t{1} << 20;

enum class CallKind { kAnalyze, kStylize };
int64_t ChargedBytes(CallKind kind, int64_t values);

// The key a client is counted under: the peer's host (gRPC's peer string
// without the port), so the connections of one machine count together.
// Behind a proxy every call has the proxy's address; the share then limits
// the proxy as one client.
std::string ClientKey(const std::string& grpc_peer);

class InflightBudget final {
 public:
  struct Options {
    int64_t max_bytes = int64_t{1} << 30;  // > 0
    // The fraction of max_bytes, and of max_calls, one client may hold:
    // (0, 1]; 1 lets one client take everything, and then no per-client
    // count applies at all (a lease outlives its call's pool place while
    // the reply streams out, so counting calls against the pool's places
    // would refuse the next call of a client whose last one is finishing).
    double max_client_share = 1.0;
    int max_calls = 1;  // the pool's places (threads + queue length), >= 1
  };
  enum class Refusal { kNone = 0, kBudgetFull, kClientShare, kNeverFits };
  // "budget_full", "client_share", "never_fits" (metric labels); "" for kNone.
  static const char* RefusalName(Refusal why);

  // Bytes claimed for one call; gives them back when destroyed. Move-only.
  class Lease final {
   public:
    Lease() = default;
    Lease(Lease&& other) noexcept { *this = std::move(other); }
    Lease& operator=(Lease&& other) noexcept;
    ~Lease() { Release(); }
    bool valid() const { return budget_ != nullptr; }
    int64_t bytes() const { return bytes_; }

   private:
    friend class InflightBudget;
    void Release();
    InflightBudget* budget_ = nullptr;
    std::string client_;
    int64_t bytes_ = 0;
  };

  explicit InflightBudget(const Options& options);
  InflightBudget(const InflightBudget&) = delete;
  InflightBudget& operator=(const InflightBudget&) = delete;

  // A lease of `bytes` for one call of `client`, or the refusal: a status
  // RESOURCE_EXHAUSTED that says which limit, what the call needs and what
  // is in use, and *why (for the metrics).
  Result<Lease> TryAcquire(const std::string& client, int64_t bytes, Refusal* why = nullptr);

  int64_t max_bytes() const { return options_.max_bytes; }
  double max_client_share() const { return options_.max_client_share; }
  int64_t client_max_bytes() const { return client_max_bytes_; }
  int client_max_calls() const { return client_max_calls_; }
  int64_t in_flight_bytes() const;
  int in_flight_calls() const;
  uint64_t refusals(Refusal why) const;

 private:
  struct ClientUse {
    int64_t bytes = 0;
    int calls = 0;
  };
  void Give(const std::string& client, int64_t bytes);

  const Options options_;
  const int64_t client_max_bytes_;
  const int client_max_calls_;
  mutable std::mutex mu_;
  int64_t bytes_ = 0;                     // guarded by mu_
  int calls_ = 0;                         // guarded by mu_
  std::map<std::string, ClientUse> use_;  // guarded by mu_; only clients holding some
  uint64_t refusals_[4] = {0, 0, 0, 0};   // guarded by mu_, by Refusal
};

// The budget a server gets when --max-inflight-bytes is 0: half the memory
// it may use (the cgroup's memory limit when there is one, else physical
// memory), leaving the rest for the process itself and the engine's
// scratch. *source says which ("cgroup memory.max 2 GiB", ...).
int64_t DefaultInflightBudget(std::string* source);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_INFLIGHT_BUDGET_H_
