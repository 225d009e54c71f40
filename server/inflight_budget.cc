#include "server/inflight_budget.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>

namespace circumplex::server {
namespace {

std::string Mebibytes(int64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return text;
}

// The first number in `path`, when the file exists and starts with one.
bool ReadNumber(const char* path, int64_t* out) {
  std::ifstream in(path);
  long long v = 0;
  if (!(in >> v) || v <= 0) return false;
  *out = v;
  return true;
}

}  // namespace

int64_t ChargedBytes(CallKind kind, int64_t values) {
  const int64_t per_value =
      kind == CallKind::kAnalyze ? kAnalyzeBytesPerValue : kStylizeBytesPerValue;
  return kBytesPerCall + std::max<int64_t>(values, 0) * per_value;
}

std::string ClientKey(const std::string& grpc_peer) {
  // "ipv4:10.0.0.1:5000", "ipv6:[::1]:5000", "unix:/path" (no port).
  const bool ip = grpc_peer.rfind("ipv4:", 0) == 0 || grpc_peer.rfind("ipv6:", 0) == 0;
  const size_t colon = grpc_peer.rfind(':');
  if (!ip || colon == std::string::npos || colon < 5) return grpc_peer;
  return grpc_peer.substr(0, colon);
}

InflightBudget::Lease& InflightBudget::Lease::operator=(Lease&& other) noexcept {
  if (this != &other) {
    Release();
    budget_ = std::exchange(other.budget_, nullptr);
    client_ = std::move(other.client_);
    bytes_ = std::exchange(other.bytes_, 0);
  }
  return *this;
}

void InflightBudget::Lease::Release() {
  if (budget_ == nullptr) return;
  budget_->Give(client_, bytes_);
  budget_ = nullptr;
  bytes_ = 0;
}

InflightBudget::InflightBudget(const Options& options)
    : options_(options),
      client_max_bytes_(static_cast<int64_t>(
          std::floor(static_cast<double>(options.max_bytes) * options.max_client_share))),
      client_max_calls_(std::max(
          1, static_cast<int>(std::ceil(options.max_calls * options.max_client_share - 1e-9)))) {}

Result<InflightBudget::Lease> InflightBudget::TryAcquire(const std::string& client, int64_t bytes,
                                                         Refusal* why) {
  Refusal refusal = Refusal::kNone;
  std::string message;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const ClientUse& use = use_[client];
    if (bytes > client_max_bytes_) {
      refusal = Refusal::kNeverFits;
      message = "this clip needs " + Mebibytes(bytes) + " of server memory, more than " +
                (client_max_bytes_ < options_.max_bytes ? "a client's share (" : "the whole (") +
                Mebibytes(client_max_bytes_) +
                ") of this server's in-flight budget; send a shorter clip";
    } else if (bytes_ + bytes > options_.max_bytes) {
      refusal = Refusal::kBudgetFull;
      message = "the server's in-flight budget is full: this clip needs " + Mebibytes(bytes) +
                ", " + Mebibytes(bytes_) + " of " + Mebibytes(options_.max_bytes) +
                " are in use; retry later";
    } else if (options_.max_client_share < 1.0 &&
               (use.calls + 1 > client_max_calls_ || use.bytes + bytes > client_max_bytes_)) {
      refusal = Refusal::kClientShare;
      message = "this client already holds " + std::to_string(use.calls) + " call(s) and " +
                Mebibytes(use.bytes) + " in flight, its share of this server (" +
                std::to_string(client_max_calls_) + " calls, " + Mebibytes(client_max_bytes_) +
                "); retry when one has finished";
    }
    if (refusal == Refusal::kNone) {
      ClientUse& u = use_[client];
      u.bytes += bytes;
      ++u.calls;
      bytes_ += bytes;
      ++calls_;
    } else {
      ++refusals_[static_cast<int>(refusal)];
      if (use.calls == 0) use_.erase(client);
    }
  }
  if (why != nullptr) *why = refusal;
  switch (refusal) {
    case Refusal::kNone: break;
    // A clip that can never fit is permanent: the same call fails again.
    case Refusal::kNeverFits:
      return OutOfRangeError(std::move(message)).WithReason(ErrorReason::kClipTooLarge);
    case Refusal::kBudgetFull:
      return ResourceExhaustedError(std::move(message)).WithReason(ErrorReason::kMemoryBudgetFull);
    case Refusal::kClientShare:
      return ResourceExhaustedError(std::move(message)).WithReason(ErrorReason::kClientShareFull);
  }
  Lease lease;
  lease.budget_ = this;
  lease.client_ = client;
  lease.bytes_ = bytes;
  return lease;
}

void InflightBudget::Give(const std::string& client, int64_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  bytes_ -= bytes;
  --calls_;
  auto it = use_.find(client);
  if (it == use_.end()) return;
  it->second.bytes -= bytes;
  if (--it->second.calls <= 0) use_.erase(it);
}

const char* InflightBudget::RefusalName(Refusal why) {
  switch (why) {
    case Refusal::kNone: return "";
    case Refusal::kBudgetFull: return "budget_full";
    case Refusal::kClientShare: return "client_share";
    case Refusal::kNeverFits: return "never_fits";
  }
  return "";
}

int64_t InflightBudget::in_flight_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

int InflightBudget::in_flight_calls() const {
  std::lock_guard<std::mutex> lock(mu_);
  return calls_;
}

uint64_t InflightBudget::refusals(Refusal why) const {
  std::lock_guard<std::mutex> lock(mu_);
  return refusals_[static_cast<int>(why)];
}

int64_t DefaultInflightBudget(std::string* source) {
  int64_t limit = 0;
  // cgroup v2, then v1 (whose "unlimited" is a huge number).
  if (ReadNumber("/sys/fs/cgroup/memory.max", &limit)) {
    *source = "half the cgroup memory limit of " + Mebibytes(limit);
  } else if (ReadNumber("/sys/fs/cgroup/memory/memory.limit_in_bytes", &limit) &&
             limit < (int64_t{1} << 60)) {
    *source = "half the cgroup memory limit of " + Mebibytes(limit);
  } else {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page = sysconf(_SC_PAGESIZE);
    limit = pages > 0 && page > 0 ? static_cast<int64_t>(pages) * page : int64_t{4} << 30;
    *source = "half the physical memory of " + Mebibytes(limit);
  }
  return std::max<int64_t>(limit / 2, int64_t{64} << 20);
}

}  // namespace circumplex::server
