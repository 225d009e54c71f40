// BundleWatcher: --watch. Polls the bundle file's modification time and
// size and calls `on_change` (Server::ReloadBundle) when either differs
// from the last look, so replacing the file reloads it without a signal.
//
// Polling rather than inotify: it works the same on a mounted volume or a
// Kubernetes ConfigMap (whose files change by symlink swap), and a reload
// is rare. A file that vanishes is not a change (a writer replacing it may
// be mid-rename); its return with new contents is.
#ifndef CIRCUMPLEX_SERVER_BUNDLE_WATCHER_H_
#define CIRCUMPLEX_SERVER_BUNDLE_WATCHER_H_

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace circumplex::server {

class BundleWatcher final {
 public:
  BundleWatcher(std::string path, std::chrono::milliseconds interval,
                std::function<void()> on_change);
  ~BundleWatcher();  // stops and joins
  BundleWatcher(const BundleWatcher&) = delete;
  BundleWatcher& operator=(const BundleWatcher&) = delete;

 private:
  void Run();

  const std::string path_;
  const std::chrono::milliseconds interval_;
  const std::function<void()> on_change_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // guarded by mu_
  std::thread thread_;
};

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_BUNDLE_WATCHER_H_
