// Helpers for the server tests: an in-process server on a loopback port
// (port 0), a stub, and requests built from real clips the way a client
// would (header, then frame batches of the BVH channel values; those
// helpers are tests/wire/wire_test_util.h's, included here).
//
// The model is models/default.bundle when it exists (the real thing), else
// the hand-built TinyModel, so the tests run before a bundle is trained;
// every comparison is against the offline engine on the same model.
#ifndef CIRCUMPLEX_TESTS_SERVER_SERVER_TEST_UTIL_H_
#define CIRCUMPLEX_TESTS_SERVER_SERVER_TEST_UTIL_H_

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "circumplex/v1/stylizer.grpc.pb.h"
#include "engine/model/bundle.h"
#include "engine/motion/bvh.h"
#include "server/request_id.h"
#include "server/request_log.h"
#include "server/server.h"
#include "tests/engine/model/tiny_model.h"
#include "tests/support/test_data.h"
#include "tests/wire/wire_test_util.h"
#include "wire/clip_codec.h"

namespace circumplex::testing {

namespace pb = ::circumplex::v1;
using server::Server;

inline std::string DefaultBundlePath() { return SourceDir() + "/models/default.bundle"; }

// The real bundle if present, else TinyModel.
inline std::shared_ptr<const Model> TestModel() {
  static const std::shared_ptr<const Model> model = [] {
    if (std::filesystem::exists(DefaultBundlePath())) {
      auto loaded = LoadBundle(DefaultBundlePath());
      if (loaded.ok()) return *loaded;
      ADD_FAILURE() << "models/default.bundle: " << loaded.status().ToString();
    }
    return std::shared_ptr<const Model>(std::make_shared<Model>(TinyModel()));
  }();
  return model;
}

inline Server::Options TestOptions() {
  Server::Options o;
  o.listen_address = "127.0.0.1:0";
  o.workers = 2;
  o.queue_length = 8;
  o.start_without_model = true;
  o.shutdown_grace_ms = 0;
  return o;
}

// Starts a server with TestModel() installed (unless `with_model` is false).
inline std::unique_ptr<Server> StartServer(const Server::Options& options = TestOptions(),
                                           bool with_model = true) {
  auto server = Server::BuildAndStart(options);
  if (!server.ok()) {
    ADD_FAILURE() << server.status().ToString();
    return nullptr;
  }
  if (with_model) (*server)->SetModel(TestModel(), server::BundleInfo{1, "test", 0});
  return std::move(server).value();
}

inline std::shared_ptr<grpc::Channel> Connect(int port) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials(), args);
}

inline std::unique_ptr<pb::StylizerService::Stub> MakeStub(int port) {
  return pb::StylizerService::NewStub(Connect(port));
}

// A test with its own in-process server (StartServer(): TestOptions(), the
// test model) and a stub on it.
class ServerStubTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer();
    ASSERT_NE(server_, nullptr);
    stub_ = MakeStub(server_->port());
  }
  std::unique_ptr<Server> server_;
  std::unique_ptr<pb::StylizerService::Stub> stub_;
};

inline std::vector<pb::AnalyzeEmotionRequest> AnalyzeRequestsFor(
    const RawBvh& raw, int frames_per_batch, const std::string& clip_id = "clip") {
  std::vector<pb::AnalyzeEmotionRequest> out(1);
  *out[0].mutable_header()->mutable_clip() = ClipHeaderFor(raw, clip_id);
  for (pb::FrameBatch& b : BatchesFor(raw, frames_per_batch)) {
    out.emplace_back();
    *out.back().mutable_frames() = std::move(b);
  }
  return out;
}

struct AnalyzeOutcome {
  grpc::Status status;
  pb::AnalyzeEmotionResponse report;
  std::string request_id;  // trailing metadata
};

// Sends every request (stopping early if the server has already answered),
// half-closes and waits for the reply. With wait_for_ready, a connection
// that fails to come up is retried until the deadline (gRPC's
// wait-for-ready), as our clients retry UNAVAILABLE.
inline AnalyzeOutcome Analyze(pb::StylizerService::Stub& stub,
                              const std::vector<pb::AnalyzeEmotionRequest>& requests,
                              std::chrono::milliseconds timeout = std::chrono::seconds(120),
                              bool wait_for_ready = false) {
  AnalyzeOutcome out;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + timeout);
  context.set_wait_for_ready(wait_for_ready);
  auto writer = stub.AnalyzeEmotion(&context, &out.report);
  for (const pb::AnalyzeEmotionRequest& r : requests) {
    if (!writer->Write(r)) break;
  }
  writer->WritesDone();
  out.status = writer->Finish();
  const auto& trailers = context.GetServerTrailingMetadata();
  const auto it = trailers.find(server::kRequestIdMetadataKey);
  if (it != trailers.end()) out.request_id = std::string(it->second.data(), it->second.size());
  return out;
}

struct StylizeOutcome {
  grpc::Status status;
  std::vector<pb::Progress> progress;
  std::vector<pb::OutputHeader> headers;
  std::vector<pb::FrameBatch> batches;
  std::vector<pb::StylizeSummary> summaries;
  int messages = 0;
};

inline std::vector<pb::StylizeRequest> StylizeRequestsFor(const RawBvh& raw, int frames_per_batch,
                                                          const pb::StylizeHeader& options) {
  std::vector<pb::StylizeRequest> out(1);
  *out[0].mutable_header() = options;
  *out[0].mutable_header()->mutable_clip() = ClipHeaderFor(raw, "stylize-clip");
  for (pb::FrameBatch& b : BatchesFor(raw, frames_per_batch)) {
    out.emplace_back();
    *out.back().mutable_frames() = std::move(b);
  }
  return out;
}

inline StylizeOutcome RunStylize(pb::StylizerService::Stub& stub,
                                 const std::vector<pb::StylizeRequest>& requests,
                                 grpc::ClientContext* context) {
  StylizeOutcome out;
  auto stream = stub.Stylize(context);
  for (const pb::StylizeRequest& r : requests) {
    if (!stream->Write(r)) break;
  }
  stream->WritesDone();
  pb::StylizeResponse response;
  while (stream->Read(&response)) {
    ++out.messages;
    switch (response.kind_case()) {
      case pb::StylizeResponse::kProgress: out.progress.push_back(response.progress()); break;
      case pb::StylizeResponse::kOutputHeader:
        out.headers.push_back(response.output_header());
        break;
      case pb::StylizeResponse::kFrames: out.batches.push_back(response.frames()); break;
      case pb::StylizeResponse::kSummary: out.summaries.push_back(response.summary()); break;
      default: break;
    }
  }
  out.status = stream->Finish();
  return out;
}

// Waits until the server's pool has no task (running or queued); returns
// the time it took, or a negative duration after `limit`.
inline std::chrono::milliseconds WaitForIdlePool(Server& server, std::chrono::milliseconds limit) {
  const auto start = std::chrono::steady_clock::now();
  while (server.pool().pending() > 0) {
    if (std::chrono::steady_clock::now() - start > limit) return std::chrono::milliseconds(-1);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                               start);
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SERVER_SERVER_TEST_UTIL_H_
