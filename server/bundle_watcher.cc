#include "server/bundle_watcher.h"

#include <sys/stat.h>

#include <utility>

namespace circumplex::server {
namespace {

struct FileStamp {
  bool exists = false;
  long long mtime_ns = 0;
  long long size = 0;
  bool operator==(const FileStamp& o) const {
    return exists == o.exists && mtime_ns == o.mtime_ns && size == o.size;
  }
};

FileStamp Stamp(const std::string& path) {
  struct stat st;
  FileStamp s;
  if (::stat(path.c_str(), &st) != 0) return s;
  s.exists = true;
  s.mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1'000'000'000LL + st.st_mtim.tv_nsec;
  s.size = static_cast<long long>(st.st_size);
  return s;
}

}  // namespace

BundleWatcher::BundleWatcher(std::string path, std::chrono::milliseconds interval,
                             std::function<void()> on_change)
    : path_(std::move(path)), interval_(interval), on_change_(std::move(on_change)) {
  thread_ = std::thread([this] { Run(); });
}

BundleWatcher::~BundleWatcher() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void BundleWatcher::Run() {
  FileStamp last = Stamp(path_);
  std::unique_lock<std::mutex> lock(mu_);
  while (!cv_.wait_for(lock, interval_, [this] { return stopping_; })) {
    const FileStamp now = Stamp(path_);
    if (!now.exists || now == last) continue;
    last = now;
    lock.unlock();
    on_change_();
    lock.lock();
  }
}

}  // namespace circumplex::server
