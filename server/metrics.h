// Metrics: the server's Prometheus metrics, and their text exposition
// (format 0.0.4, written by hand: no client library in Debian).
//
//   circumplex_requests_total{method,code}            counter
//   circumplex_request_duration_seconds{method}       histogram, call start to status
//   circumplex_stage_duration_seconds{method,stage}   histogram: queue (waiting for a
//       worker), analysis (AnalyzeEmotion), and Stylize's engine stages
//   circumplex_frames_received_total{method}          counter, frames uploaded
//   circumplex_frames_sent_total{method}              counter, frames streamed back
//   circumplex_queue_depth                            gauge, calls holding a place
//       but not running (uploading or waiting)
//   circumplex_busy_workers / circumplex_workers / circumplex_queue_length  gauges
//   circumplex_bundle_info{hash,format_version,path}  gauge, 1 for the serving bundle
//   circumplex_bundle_load_duration_seconds           gauge, its load + validation time
//   circumplex_bundle_loaded_timestamp_seconds        gauge, Unix time it went in
//   circumplex_bundle_reloads_total{result}           counter, ok / failed
//
// One object per Server (tests run several in one process); every method
// is thread-safe. Pool gauges are read at scrape time.
#ifndef CIRCUMPLEX_SERVER_METRICS_H_
#define CIRCUMPLEX_SERVER_METRICS_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "server/inflight_budget.h"
#include "server/request_log.h"
#include "server/work_pool.h"

namespace circumplex::server {

// Cumulative-bucket histogram in seconds.
class Histogram final {
 public:
  explicit Histogram(const std::vector<double>* bounds)
      : bounds_(bounds), counts_(bounds->size()) {}
  void Observe(double seconds);
  // Appends the _bucket, _sum and _count lines; `labels` is "" or `k="v",...`.
  void Write(const std::string& name, const std::string& labels, std::string* out) const;
  uint64_t count() const { return count_; }

 private:
  const std::vector<double>* bounds_;
  std::vector<uint64_t> counts_;  // per bucket, not cumulative
  double sum_ = 0;
  uint64_t count_ = 0;
};

class Metrics final {
 public:
  Metrics();

  // One finished call (from its OnDone).
  void ObserveRequest(const RequestRecord& record);
  // The bundle now serving, and how long it took to load and check.
  void SetBundle(const std::string& path, const std::string& hash, int format_version,
                 double load_seconds);
  void CountReload(bool ok);
  // A call refused at admission: "queue_full", "budget_full",
  // "client_share" or "never_fits".
  void CountRefusal(const std::string& reason);

  // The text exposition; `pool` and `budget` supply the gauges (either may
  // be null).
  std::string Render(const WorkPool* pool, const InflightBudget* budget = nullptr) const;

  // For tests: circumplex_requests_total{method,code}.
  uint64_t RequestCount(const std::string& method, const std::string& code) const;

 private:
  mutable std::mutex mu_;
  const std::vector<double> latency_bounds_;
  std::map<std::pair<std::string, std::string>, uint64_t> requests_;  // (method, code)
  std::map<std::string, Histogram> durations_;                        // method
  std::map<std::pair<std::string, std::string>, Histogram> stages_;   // (method, stage)
  std::map<std::string, uint64_t> frames_in_, frames_out_;            // method
  std::string bundle_path_, bundle_hash_;
  int bundle_format_ = 0;
  double bundle_load_s_ = 0, bundle_loaded_at_ = 0;
  bool have_bundle_ = false;
  uint64_t reloads_ok_ = 0, reloads_failed_ = 0;
  std::map<std::string, uint64_t> refusals_;  // reason
};

// `s` escaped for a label value (backslash, quote, newline).
std::string EscapeLabelValue(const std::string& s);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_METRICS_H_
