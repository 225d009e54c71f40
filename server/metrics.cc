#include "server/metrics.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "engine/common/allocator_tuning.h"

namespace circumplex::server {
namespace {

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// Bucket bounds as people write them ("0.0025", not 0.0025000000000000001).
std::string Bound(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

void Header(const std::string& name, const char* type, const char* help, std::string* out) {
  *out += "# HELP " + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

void Sample(const std::string& name, const std::string& labels, const std::string& value,
            std::string* out) {
  *out += name;
  if (!labels.empty()) *out += "{" + labels + "}";
  *out += " " + value + "\n";
}

std::string Label(const char* key, const std::string& value) {
  return std::string(key) + "=\"" + EscapeLabelValue(value) + "\"";
}

}  // namespace

std::string EscapeLabelValue(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

void Histogram::Observe(double seconds) {
  size_t i = 0;
  while (i < bounds_->size() && seconds > (*bounds_)[i]) ++i;
  if (i < counts_.size()) ++counts_[i];
  sum_ += seconds;
  ++count_;
}

void Histogram::Write(const std::string& name, const std::string& labels, std::string* out) const {
  const std::string prefix = labels.empty() ? "" : labels + ",";
  uint64_t cumulative = 0;
  for (size_t i = 0; i < bounds_->size(); ++i) {
    cumulative += counts_[i];
    Sample(name + "_bucket", prefix + "le=\"" + Bound((*bounds_)[i]) + "\"",
           std::to_string(cumulative), out);
  }
  Sample(name + "_bucket", prefix + "le=\"+Inf\"", std::to_string(count_), out);
  Sample(name + "_sum", labels, Num(sum_), out);
  Sample(name + "_count", labels, std::to_string(count_), out);
}

// Analysis of a clip takes milliseconds; a Stylize optimisation seconds to
// minutes: the buckets span both.
Metrics::Metrics()
    : latency_bounds_{0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                      1,     2.5,    5,     10,   30,    60,   120, 300,  600} {}

void Metrics::ObserveRequest(const RequestRecord& record) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{record.method, GrpcCodeName(record.code)}];
  durations_.try_emplace(record.method, &latency_bounds_)
      .first->second.Observe(record.duration_ms / 1000.0);
  for (const auto& [stage, seconds] : record.stages) {
    stages_.try_emplace({record.method, stage}, &latency_bounds_).first->second.Observe(seconds);
  }
  frames_in_[record.method] += static_cast<uint64_t>(std::max(0, record.frames_in));
  frames_out_[record.method] += static_cast<uint64_t>(std::max(0, record.frames_out));
}

void Metrics::SetBundle(const std::string& path, const std::string& hash, int format_version,
                        double load_seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  have_bundle_ = true;
  bundle_path_ = path;
  bundle_hash_ = hash;
  bundle_format_ = format_version;
  bundle_load_s_ = load_seconds;
  bundle_loaded_at_ =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void Metrics::CountReload(bool ok) {
  std::lock_guard<std::mutex> lock(mu_);
  ++(ok ? reloads_ok_ : reloads_failed_);
}

void Metrics::CountRefusal(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mu_);
  ++refusals_[reason];
}

uint64_t Metrics::RequestCount(const std::string& method, const std::string& code) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = requests_.find({method, code});
  return it == requests_.end() ? 0 : it->second;
}

std::string Metrics::Render(const WorkPool* pool, const InflightBudget* budget) const {
  std::string out;
  std::lock_guard<std::mutex> lock(mu_);
  std::string name = "circumplex_requests_total";
  Header(name, "counter", "Finished calls by method and gRPC status code.", &out);
  for (const auto& [key, n] : requests_) {
    Sample(name, Label("method", key.first) + "," + Label("code", key.second), std::to_string(n),
           &out);
  }
  name = "circumplex_request_duration_seconds";
  Header(name, "histogram", "Call duration from its start to its status, seconds.", &out);
  for (const auto& [method, h] : durations_) h.Write(name, Label("method", method), &out);
  name = "circumplex_stage_duration_seconds";
  Header(name, "histogram",
         "Time per stage of a call (queue: waiting for a worker; analysis; Stylize's engine "
         "stages), seconds.",
         &out);
  for (const auto& [key, h] : stages_) {
    h.Write(name, Label("method", key.first) + "," + Label("stage", key.second), &out);
  }
  name = "circumplex_frames_received_total";
  Header(name, "counter", "Frames received in requests.", &out);
  for (const auto& [method, n] : frames_in_) {
    Sample(name, Label("method", method), std::to_string(n), &out);
  }
  name = "circumplex_frames_sent_total";
  Header(name, "counter", "Frames sent back (edited clips).", &out);
  for (const auto& [method, n] : frames_out_) {
    Sample(name, Label("method", method), std::to_string(n), &out);
  }
  if (pool != nullptr) {
    const int busy = pool->busy();
    Header("circumplex_queue_depth", "gauge",
           "Calls holding a worker place but not running (uploading or waiting).", &out);
    Sample("circumplex_queue_depth", "", std::to_string(std::max(0, pool->pending() - busy)), &out);
    Header("circumplex_busy_workers", "gauge", "Engine threads running a call.", &out);
    Sample("circumplex_busy_workers", "", std::to_string(busy), &out);
    Header("circumplex_workers", "gauge", "Engine threads.", &out);
    Sample("circumplex_workers", "", std::to_string(pool->num_threads()), &out);
    Header("circumplex_queue_length", "gauge", "Places for calls waiting for a worker.", &out);
    Sample("circumplex_queue_length", "", std::to_string(pool->queue_length()), &out);
  }
  if (budget != nullptr) {
    Header("circumplex_inflight_bytes", "gauge",
           "Bytes of clip data the calls in flight hold (uploading, queued, running), as charged "
           "against the budget.",
           &out);
    Sample("circumplex_inflight_bytes", "", std::to_string(budget->in_flight_bytes()), &out);
    Header("circumplex_inflight_budget_bytes", "gauge",
           "The in-flight budget (--max-inflight-bytes).", &out);
    Sample("circumplex_inflight_budget_bytes", "", std::to_string(budget->max_bytes()), &out);
  }
  if (const int64_t heap = HeapBytesInUse(); heap >= 0) {
    Header("circumplex_heap_in_use_bytes", "gauge",
           "Bytes in live heap blocks (glibc mallinfo2), without the free memory the allocator "
           "keeps: a leak shows here apart from fragmentation.",
           &out);
    Sample("circumplex_heap_in_use_bytes", "", std::to_string(heap), &out);
  }
  name = "circumplex_admission_refusals_total";
  Header(name, "counter",
         "Calls refused at their header by reason: queue_full (no worker place), budget_full, "
         "client_share (one client's share used), never_fits (larger than the budget).",
         &out);
  for (const char* reason : {"queue_full", "budget_full", "client_share", "never_fits"}) {
    const auto it = refusals_.find(reason);
    Sample(name, Label("reason", reason), std::to_string(it == refusals_.end() ? 0 : it->second),
           &out);
  }
  if (have_bundle_) {
    Header("circumplex_bundle_info", "gauge", "The model bundle serving (value 1).", &out);
    Sample("circumplex_bundle_info",
           Label("hash", bundle_hash_) + "," +
               Label("format_version", std::to_string(bundle_format_)) + "," +
               Label("path", bundle_path_),
           "1", &out);
    Header("circumplex_bundle_load_duration_seconds", "gauge",
           "Time to read and validate the serving bundle, seconds.", &out);
    Sample("circumplex_bundle_load_duration_seconds", "", Num(bundle_load_s_), &out);
    Header("circumplex_bundle_loaded_timestamp_seconds", "gauge",
           "Unix time the serving bundle was installed.", &out);
    Sample("circumplex_bundle_loaded_timestamp_seconds", "", Num(bundle_loaded_at_), &out);
  }
  name = "circumplex_bundle_reloads_total";
  Header(name, "counter", "Bundle reloads (SIGHUP or --watch) by result.", &out);
  Sample(name, Label("result", "ok"), std::to_string(reloads_ok_), &out);
  Sample(name, Label("result", "failed"), std::to_string(reloads_failed_), &out);
  return out;
}

}  // namespace circumplex::server
