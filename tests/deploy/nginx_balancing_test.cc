// The scale-out topology of deploy/docker-compose.scale.yml, natively: two
// circumplex-server processes and Debian's nginx on loopback, nginx's
// config rendered from the repository's deploy/nginx/circumplex.conf.template
// with the ports substituted (as the nginx image renders it from env vars).
// Calls go through nginx with the generated stubs; each server logs one line
// per request, which says who served what.
//
// Skips, saying so, without nginx (scripts/setup-deps installs it).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <nlohmann/json.hpp>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "server/inflight_budget.h"
#include "tests/client/server_process.h"
#include "tests/support/child_process.h"
#include "tests/wire/wire_test_util.h"

namespace circumplex {
namespace {

namespace pb = ::circumplex::v1;
using Clock = std::chrono::steady_clock;
using testing::ChildProcess;

constexpr int kConcurrency = 4;

std::string NginxBinary() {
  for (const char* path : {"/usr/sbin/nginx", "/usr/bin/nginx"}) {
    if (access(path, X_OK) == 0) return path;
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (size_t at; (at = text.find(from)) != std::string::npos;) text.replace(at, from.size(), to);
  return text;
}

// nginx with the repository's template behind a minimal main config (what
// the nginx image's own nginx.conf provides: events{}, http{} including
// conf.d/), everything under a temporary prefix.
class Nginx {
 public:
  static std::unique_ptr<Nginx> Start(const std::vector<int>& upstream_ports, std::string* error) {
    auto n = std::unique_ptr<Nginx>(new Nginx());
    n->prefix_ = ::testing::TempDir() + "/nginx-" + std::to_string(getpid());
    const std::string mkdir = "mkdir -p " + n->prefix_ + "/temp " + n->prefix_ + "/logs";
    if (std::system(mkdir.c_str()) != 0) {
      *error = "cannot create " + n->prefix_;
      return nullptr;
    }
    std::string servers;
    for (const int port : upstream_ports) {
      // fail_timeout 1 s (compose: 10 s) so the run sees nginx try the dead
      // replica again, get "connection refused" and move on.
      servers += "server 127.0.0.1:" + std::to_string(port) + " max_fails=1 fail_timeout=1s; ";
    }
    n->port_ = testing::UnusedPort();
    std::string conf =
        testing::ReadWholeFile(testing::SourceDir() + "/deploy/nginx/circumplex.conf.template");
    if (conf.find("${CIRCUMPLEX_UPSTREAM_SERVERS}") == std::string::npos) {
      *error = "the template has no ${CIRCUMPLEX_UPSTREAM_SERVERS}";
      return nullptr;
    }
    conf = Replace(conf, "${CIRCUMPLEX_UPSTREAM_SERVERS}", servers);
    conf = Replace(conf, "${CIRCUMPLEX_NGINX_LISTEN}", "127.0.0.1:" + std::to_string(n->port_));
    if (conf.find("${CIRCUMPLEX_") != std::string::npos) {
      *error = "the template has a placeholder this test does not know";
      return nullptr;
    }
    std::ofstream(n->prefix_ + "/circumplex.conf") << conf;
    const std::string t = n->prefix_ + "/temp/";
    std::ofstream(n->prefix_ + "/nginx.conf")
        << "daemon off;\n"
        << "worker_processes 1;\n"
        << (geteuid() == 0 ? "user root;\n" : "")  // temp dirs stay writable
        << "pid " << n->prefix_ << "/nginx.pid;\n"
        << "error_log stderr warn;\n"
        << "events { worker_connections 512; }\n"
        << "http {\n"
        << "  log_format upstream '$request_uri $status upstream=$upstream_addr "
           "upstream_status=$upstream_status';\n"
        << "  access_log " << n->prefix_ << "/logs/access.log upstream;\n"
        << "  client_body_temp_path " << t << "body;\n  proxy_temp_path " << t << "proxy;\n"
        << "  fastcgi_temp_path " << t << "fastcgi;\n  uwsgi_temp_path " << t << "uwsgi;\n"
        << "  scgi_temp_path " << t << "scgi;\n"
        << "  include " << n->prefix_ << "/circumplex.conf;\n"
        << "}\n";
    n->process_ = ChildProcess::Start(
        {NginxBinary(), "-p", n->prefix_ + "/", "-c", n->prefix_ + "/nginx.conf", "-e", "stderr"},
        n->prefix_ + "/logs/stderr.log", error);
    if (n->process_ == nullptr) return nullptr;
    if (!testing::WaitForPort(n->port_, std::chrono::seconds(20))) {
      *error = "nginx did not listen on " + std::to_string(n->port_) + ":\n" + n->ErrorLog();
      return nullptr;
    }
    return n;
  }
  ~Nginx() {
    if (process_) process_->Kill(SIGQUIT);
  }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string ErrorLog() const { return process_ ? process_->Stderr() : ""; }
  std::string AccessLog() const { return testing::ReadWholeFile(prefix_ + "/logs/access.log"); }

 private:
  Nginx() = default;
  std::string prefix_;
  int port_ = 0;
  std::unique_ptr<ChildProcess> process_;
};

struct Outcome {
  Clock::time_point start, finish;
  grpc::StatusCode code;
  std::string message;
};

// `total` AnalyzeEmotion calls (the sample clip as one BVH-text header)
// from kConcurrency threads, each on its own connection to `address`.
// `after_each(n)` runs after the n-th call finishes (1-based, any thread).
std::vector<Outcome> RunCalls(const std::string& address, int total,
                              const std::function<void(int)>& after_each) {
  pb::AnalyzeEmotionRequest request;
  request.mutable_header()->mutable_clip()->set_bvh_text(
      testing::ReadWholeFile(testing::SampleClip()));
  request.mutable_header()->mutable_clip()->set_clip_id("nginx-test");
  std::atomic<int> started{0}, finished{0};
  std::mutex mu;
  std::vector<Outcome> outcomes;
  std::vector<std::thread> threads;
  for (int i = 0; i < kConcurrency; ++i) {
    threads.emplace_back([&, i]() {
      grpc::ChannelArguments args;
      args.SetInt("circumplex.test_client", i);  // a connection per thread
      auto stub = pb::StylizerService::NewStub(
          grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
      while (started++ < total) {
        grpc::ClientContext context;
        context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
        Outcome o;
        o.start = Clock::now();
        pb::AnalyzeEmotionResponse report;
        auto writer = stub->AnalyzeEmotion(&context, &report);
        writer->Write(request);
        writer->WritesDone();
        const grpc::Status status = writer->Finish();
        o.finish = Clock::now();
        o.code = status.error_code();
        o.message = status.error_message();
        if (status.ok() && !report.has_point()) {
          o.code = grpc::StatusCode::INTERNAL;
          o.message = "OK without a point";
        }
        {
          std::lock_guard<std::mutex> lock(mu);
          outcomes.push_back(o);
        }
        if (after_each) after_each(++finished);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  return outcomes;
}

int Served(const ChildProcess& server) {
  return testing::CountLines(server.Stderr(), {"method=AnalyzeEmotion", "status=OK"});
}

class NginxBalancing : public ::testing::Test {
 protected:
  void SetUp() override { StartTopology({}); }
  // Two one-worker servers (with `flags` besides) behind nginx.
  void StartTopology(const std::vector<std::string>& flags) {
    if (NginxBinary().empty()) GTEST_SKIP() << "nginx is not installed (scripts/setup-deps)";
    std::string error;
    std::vector<std::string> all = {"--workers", "1"};
    all.insert(all.end(), flags.begin(), flags.end());
    for (int i = 0; i < 2; ++i) {
      const std::string log = ::testing::TempDir() + "/nginx-upstream-" + std::to_string(i) + "-" +
                              std::to_string(getpid()) + "-" +
                              ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                              ".log";
      servers_.push_back(
          testing::StartServerProcess(all, log, std::chrono::seconds(120), &ports_[i], &error));
      ASSERT_NE(servers_.back(), nullptr) << error;
    }
    nginx_ = Nginx::Start({ports_[0], ports_[1]}, &error);
    ASSERT_NE(nginx_, nullptr) << error;
  }
  void TearDown() override {
    if (HasFailure() && nginx_) {
      std::printf("nginx error log:\n%s\n", nginx_->ErrorLog().c_str());
    }
  }

  std::vector<std::unique_ptr<ChildProcess>> servers_;
  int ports_[2] = {0, 0};
  std::unique_ptr<Nginx> nginx_;
};

TEST_F(NginxBalancing, TwoHundredCallsAreSpreadOverBothServers) {
  const auto outcomes = RunCalls(nginx_->address(), 200, nullptr);
  ASSERT_EQ(outcomes.size(), 200u);
  for (const Outcome& o : outcomes) {
    ASSERT_EQ(o.code, grpc::StatusCode::OK) << o.message;
  }
  // A server writes its request line just after the reply went out: give
  // the last ones a moment to land.
  int a = 0, b = 0;
  for (int tries = 0; tries < 50 && a + b < 200; ++tries) {
    if (tries > 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    a = Served(*servers_[0]);
    b = Served(*servers_[1]);
  }
  std::printf("200 calls through nginx: server A served %d, server B served %d\n", a, b);
  // Every call was served exactly once, and round robin used both (nginx
  // balances calls, not connections: four client connections still spread).
  EXPECT_EQ(a + b, 200);
  EXPECT_GE(a, 40);
  EXPECT_GE(b, 40);
  EXPECT_EQ(
      testing::CountLines(nginx_->AccessLog(), {"/circumplex.v1.StylizerService/AnalyzeEmotion"}),
      200);
}

TEST_F(NginxBalancing, CallsKeepSucceedingWhenAServerIsKilledMidRun) {
  constexpr int kTotal = 120, kKillAfter = 30;
  std::mutex mu;
  Clock::time_point killed_at = Clock::time_point::max();
  int served_by_a_at_kill = 0;
  const auto outcomes = RunCalls(nginx_->address(), kTotal, [&](int n) {
    if (n != kKillAfter) return;
    std::lock_guard<std::mutex> lock(mu);
    servers_[1]->Kill(SIGKILL);  // calls are in flight on both servers
    killed_at = Clock::now();
    served_by_a_at_kill = Served(*servers_[0]);
  });
  ASSERT_EQ(outcomes.size(), static_cast<size_t>(kTotal));
  ASSERT_NE(killed_at, Clock::time_point::max());

  int failed = 0, after_kill = 0;
  for (const Outcome& o : outcomes) {
    if (o.code == grpc::StatusCode::OK) continue;
    ++failed;
    // Only a call the dead server was working on may fail (nginx cannot
    // replay a request body it already streamed). nginx ends it with a 502
    // (the client's UNAVAILABLE) or, when it had begun the reply, with an
    // RST_STREAM NO_ERROR, which gRPC reports as INTERNAL.
    EXPECT_LT(o.start, killed_at) << "a call started after the kill failed: " << o.message;
    const bool reset =
        o.code == grpc::StatusCode::INTERNAL && o.message.find("RST_STREAM") != std::string::npos;
    EXPECT_TRUE(o.code == grpc::StatusCode::UNAVAILABLE || reset)
        << "code " << o.code << ": " << o.message;
  }
  for (const Outcome& o : outcomes) after_kill += o.start > killed_at ? 1 : 0;
  int a_after = Served(*servers_[0]) - served_by_a_at_kill;
  for (int tries = 0; tries < 50 && a_after < after_kill; ++tries) {  // log lines lag replies
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    a_after = Served(*servers_[0]) - served_by_a_at_kill;
  }
  std::printf(
      "kill mid-run: %d calls, %d failed (in flight on the killed server), %d started "
      "after the kill, all served by the survivor (%d)\n",
      kTotal, failed, after_kill, a_after);
  EXPECT_LE(failed, kConcurrency);
  EXPECT_GE(after_kill, kTotal / 2);  // most of the run is after the kill
  EXPECT_GE(a_after, after_kill);
  EXPECT_TRUE(servers_[0]->Running());

  // Once fail_timeout (1 s here) has passed nginx tries the dead replica
  // again: the connection is refused and grpc_next_upstream sends the call
  // to the survivor, so the caller never sees it. nginx keeps time in whole
  // seconds and skips a failed peer while `now - checked <= fail_timeout`,
  // so the retry comes 1 to 2 s after the last failure: keep calling in
  // small batches until the log shows it (or 6 s have passed).
  constexpr char kRefused[] = "(111: Connection refused) while connecting to upstream";
  int more_calls = 0;
  std::string log;
  const Clock::time_point give_up = Clock::now() + std::chrono::seconds(6);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const auto retried = RunCalls(nginx_->address(), 5, nullptr);
    more_calls += static_cast<int>(retried.size());
    for (const Outcome& o : retried) EXPECT_EQ(o.code, grpc::StatusCode::OK) << o.message;
    log = nginx_->ErrorLog();
  } while (log.find(kRefused) == std::string::npos && Clock::now() < give_up);
  EXPECT_NE(log.find(kRefused), std::string::npos) << log;
  std::printf(
      "after fail_timeout: %d more calls, %d refused connections retried on the "
      "survivor, all OK\n",
      more_calls, testing::CountLines(log, {"Connection refused"}));
}

// Issue 12's whole libraries through the topology: `circumplex stylize` of
// a folder of 40 clips (the sample clip under 40 names) with -j 4 through
// nginx, one replica SIGKILLed once 10 outputs are written. The calls in
// flight on it fail (502: UNAVAILABLE, or a reset stream once the reply
// had begun) and the batch sends them again, so all 40 arrive and the
// summary says so.
TEST_F(NginxBalancing, ABatchOfFortyClipsCompletesWhenAServerIsKilledMidBatch) {
  namespace fs = std::filesystem;
  constexpr int kClips = 40, kKillAfter = 10;
  const std::string lib = testing::MakeTempDir("nginx_batch_lib");
  const std::string out = testing::UniqueTempPath("nginx_batch_out");
  for (int i = 0; i < kClips; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/clip_%02d.bvh", i);
    fs::create_symlink(testing::SampleClip(), lib + name);
  }
  auto written = [&]() {
    int n = 0;
    std::error_code ec;
    for (fs::directory_iterator it(out, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
      const std::string name = it->path().filename().string();
      n += name[0] != '.' && it->path().extension() == ".bvh" ? 1 : 0;
    }
    return n;
  };
  const std::string table = out + ".json";
  std::string error;
  const Clock::time_point start = Clock::now();
  auto client = ChildProcess::Start(
      {"/bin/sh", "-c",
       testing::ClientTool() + " stylize --json -j 4 --passes 1 --to sad " + lib + " --out-dir " +
           out + " --server " + nginx_->address() + " > " + table},
      out + ".stderr", &error);
  ASSERT_NE(client, nullptr) << error;
  int at_kill = -1;
  int b_before_kill = 0;
  const Clock::time_point give_up = start + std::chrono::seconds(60);
  while (client->Running() && Clock::now() < give_up) {
    if (at_kill < 0 && written() >= kKillAfter) {
      servers_[1]->Kill(SIGKILL);
      at_kill = written();
      b_before_kill = testing::CountLines(servers_[1]->Stderr(), {"method=Stylize", "status=OK"});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  client->WaitExit(std::chrono::seconds(60));                      // reaps it, if not yet
  const int exit_code = client->Running() ? -1 : client->Kill(0);  // the code, once reaped
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_EQ(exit_code, 0) << testing::ReadWholeFile(table) << client->Stderr();
  ASSERT_GE(at_kill, kKillAfter) << "the batch ended before the kill";
  EXPECT_LT(at_kill, kClips) << "the kill came after the last file";

  const nlohmann::json j = nlohmann::json::parse(testing::ReadWholeFile(table));
  const nlohmann::json& summary = j["summary"];
  EXPECT_EQ(summary["files"], kClips);
  EXPECT_EQ(summary["ok"], kClips);
  EXPECT_EQ(summary["failed"], 0);
  EXPECT_EQ(summary["retryable"], 0);
  EXPECT_EQ(summary["skipped"], 0);
  EXPECT_EQ(summary["exit_code"], 0);
  ASSERT_EQ(j["files"].size(), static_cast<size_t>(kClips));
  int retried = 0;
  for (const nlohmann::json& row : j["files"]) {
    EXPECT_EQ(row["result"], "ok") << row;
    EXPECT_TRUE(row["after"].is_object()) << row;
    retried += row["attempts"].get<int>() > 1 ? 1 : 0;
  }
  // Every output is there, whole (a clip the BVH reader takes), and no
  // temporary file is left.
  EXPECT_EQ(written(), kClips);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    ++entries;
    const auto clip = ReadBvhFile(e.path().string());
    EXPECT_TRUE(clip.ok()) << e.path() << ": " << clip.status().ToString();
  }
  EXPECT_EQ(entries, kClips);
  // Both replicas served part of the batch; the survivor did the rest.
  int a = 0;
  for (int tries = 0; tries < 50 && a + b_before_kill < kClips; ++tries) {
    if (tries > 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    a = testing::CountLines(servers_[0]->Stderr(), {"method=Stylize", "status=OK"});
  }
  std::printf(
      "batch of %d clips through nginx in %.1f s: replica B killed with %d outputs written "
      "(it had served %d), %d files needed a retry, replica A served %d\n",
      kClips, seconds, at_kill, b_before_kill, retried, a);
  EXPECT_GE(b_before_kill, 1);
  EXPECT_GE(a + b_before_kill, kClips);
  EXPECT_TRUE(servers_[0]->Running());
}

// Issue 16's flood through the topology: 24 concurrent uploads of a large
// clip to replicas whose in-flight budgets hold one each. Each call is
// served or refused for the budget, and no replica dies.
class NginxFlood : public NginxBalancing {
 protected:
  void SetUp() override {}
};

TEST_F(NginxFlood, NoReplicaDiesUnderAFloodOfLargeUploads) {
  CIRCUMPLEX_REQUIRE_DATA();
  RawBvh raw = testing::LoadRaw(testing::BandaiClip("dataset-1_walk_normal_001.bvh"));
  const size_t row = static_cast<size_t>(raw.skeleton.num_channels());
  const int source_frames = raw.num_frames;
  constexpr int kFrames = 10000;
  for (int f = source_frames; f < kFrames; ++f) {
    raw.values.insert(raw.values.end(), raw.values.begin() + (f % source_frames) * row,
                      raw.values.begin() + (f % source_frames + 1) * row);
  }
  raw.num_frames = kFrames;
  // What the server charges an Analyze call (server/inflight_budget.h).
  const int64_t charge =
      server::kBytesPerCall + static_cast<int64_t>(kFrames * row) * server::kAnalyzeBytesPerValue;
  StartTopology(
      {"--max-inflight-bytes", std::to_string(charge + charge / 2), "--max-clip-seconds", "3600"});
  if (HasFatalFailure() || IsSkipped()) return;
  std::vector<pb::AnalyzeEmotionRequest> requests(1);
  *requests[0].mutable_header()->mutable_clip() = testing::ClipHeaderFor(raw, "flood");
  for (pb::FrameBatch& b : testing::BatchesFor(raw, 2000)) {
    requests.emplace_back();
    *requests.back().mutable_frames() = std::move(b);
  }
  constexpr int kUploads = 24;
  std::vector<grpc::Status> statuses(kUploads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kUploads; ++i) {
    threads.emplace_back([&, i] {
      grpc::ChannelArguments args;
      args.SetInt("circumplex.test_client", i);  // a connection per upload
      auto stub = pb::StylizerService::NewStub(
          grpc::CreateCustomChannel(nginx_->address(), grpc::InsecureChannelCredentials(), args));
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
      pb::AnalyzeEmotionResponse report;
      auto writer = stub->AnalyzeEmotion(&context, &report);
      for (const pb::AnalyzeEmotionRequest& r : requests) {
        if (!writer->Write(r)) break;
      }
      writer->WritesDone();
      statuses[i] = writer->Finish();
    });
  }
  for (std::thread& t : threads) t.join();
  int served = 0, refused = 0;
  for (const grpc::Status& s : statuses) {
    if (s.ok()) {
      ++served;
      continue;
    }
    ++refused;
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
    EXPECT_NE(s.error_message().find("in-flight budget"), std::string::npos) << s.error_message();
  }
  std::printf("flood through nginx: %d uploads of %d frames, %d served, %d refused\n", kUploads,
              kFrames, served, refused);
  EXPECT_GE(served, 2);
  EXPECT_GE(refused, 1);
  for (const auto& server : servers_) EXPECT_TRUE(server->Running());
  const auto after = RunCalls(nginx_->address(), 8, nullptr);
  for (const Outcome& o : after) EXPECT_EQ(o.code, grpc::StatusCode::OK) << o.message;
}

}  // namespace
}  // namespace circumplex
