// AnalyzeEmotion and GetModelInfo through the generated stubs against an
// in-process server on a loopback port: results equal the offline engine's.
#include <atomic>
#include <cmath>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/model/analyzer.h"
#include "tests/server/server_test_util.h"
#include "tests/support/error_details.h"

namespace circumplex::testing {
namespace {

AnalysisReport Offline(const RawBvh& raw, int window_stride = 1) {
  auto clip = BuildClip(raw);
  EXPECT_TRUE(clip.ok());
  AnalyzeOptions options;
  options.window_stride = window_stride;
  auto report = AnalyzeClip(*TestModel(), *clip, options);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  return std::move(report).value();
}

// Exact equality: the server builds the very clip LoadBvhClip does and runs
// the same code on the same model.
void ExpectSameReport(const pb::AnalyzeEmotionResponse& got, const AnalysisReport& want) {
  EXPECT_EQ(got.point().valence(), want.point.valence);
  EXPECT_EQ(got.point().arousal(), want.point.arousal);
  EXPECT_EQ(static_cast<int>(got.quadrant()), static_cast<int>(want.quadrant));
  EXPECT_EQ(got.nearest_word(), want.nearest_word);
  ASSERT_EQ(got.cluster_occupancy_size(), static_cast<int>(want.cluster_occupancy.size()));
  for (int c = 0; c < got.cluster_occupancy_size(); ++c) {
    EXPECT_EQ(got.cluster_occupancy(c), want.cluster_occupancy[c]);
  }
  ASSERT_EQ(got.timeline_size(), static_cast<int>(want.timeline.size()));
  for (int w = 0; w < got.timeline_size(); ++w) {
    EXPECT_EQ(got.timeline(w).time_s(), want.timeline[w].time_s);
    EXPECT_EQ(got.timeline(w).point().valence(), want.timeline[w].point.valence);
    EXPECT_EQ(got.timeline(w).point().arousal(), want.timeline[w].point.arousal);
    EXPECT_EQ(got.timeline(w).cluster(), want.timeline[w].cluster);
  }
  EXPECT_EQ(got.source_frames(), want.source_frames);
  EXPECT_EQ(got.analyzed_frames(), want.analysed_frames);
  EXPECT_EQ(got.unit_name(), want.body.unit_name);
  EXPECT_EQ(got.body_height_m(), want.body.height_m);
}

// A long clip: the frames of `raw` repeated `times` times.
RawBvh Repeated(const RawBvh& raw, int times) {
  RawBvh out{raw.skeleton, raw.frame_time_s, raw.num_frames * times, {}};
  for (int i = 0; i < times; ++i)
    out.values.insert(out.values.end(), raw.values.begin(), raw.values.end());
  return out;
}

class AnalyzeTest : public ServerStubTest {};

TEST_F(AnalyzeTest, RealClipOverManyBatchesEqualsOfflineEngine) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_walk_not-confident_001.bvh"));
  const AnalysisReport want = Offline(raw);
  // 481 frames in batches of 13: 38 batches, the last one short.
  const AnalyzeOutcome got = Analyze(*stub_, AnalyzeRequestsFor(raw, 13, "walk"));
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_EQ(got.report.clip_id(), "walk");
  ExpectSameReport(got.report, want);
  EXPECT_FALSE(got.request_id.empty());
}

// A request id the client (or its proxy) sends is the call's id, returned
// under both trailer keys; a W3C traceparent gives its trace id.
TEST_F(AnalyzeTest, TheClientsRequestIdComesBackInTheTrailers) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const std::vector<pb::AnalyzeEmotionRequest> requests = AnalyzeRequestsFor(raw, 64);
  struct Case {
    std::string key, value, want;
  };
  for (const Case& c :
       {Case{"x-request-id", "pipeline-7:shot-12", "pipeline-7:shot-12"},
        Case{"traceparent", "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01",
             "4bf92f3577b34da6a3ce929d0e0e4736"}}) {
    grpc::ClientContext context;
    context.AddMetadata(c.key, c.value);
    pb::AnalyzeEmotionResponse report;
    auto writer = stub_->AnalyzeEmotion(&context, &report);
    for (const pb::AnalyzeEmotionRequest& r : requests) ASSERT_TRUE(writer->Write(r));
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    ASSERT_TRUE(status.ok()) << status.error_message();
    const auto& trailers = context.GetServerTrailingMetadata();
    for (const char* key : {server::kXRequestIdMetadataKey, server::kRequestIdMetadataKey}) {
      const auto it = trailers.find(key);
      ASSERT_NE(it, trailers.end()) << key;
      EXPECT_EQ(std::string(it->second.data(), it->second.size()), c.want) << key;
    }
  }
}

TEST_F(AnalyzeTest, BatchSizeDoesNotMatter) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const AnalyzeOutcome one = Analyze(*stub_, AnalyzeRequestsFor(raw, raw.num_frames));
  const AnalyzeOutcome each = Analyze(*stub_, AnalyzeRequestsFor(raw, 1));
  ASSERT_TRUE(one.status.ok()) << one.status.error_message();
  ASSERT_TRUE(each.status.ok()) << each.status.error_message();
  EXPECT_EQ(one.report.SerializeAsString(), each.report.SerializeAsString());
}

TEST_F(AnalyzeTest, BvhTextHeaderEqualsFrameBatches) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string path = BandaiClip("dataset-1_bow_active_001.bvh");
  std::vector<pb::AnalyzeEmotionRequest> text(1);
  text[0].mutable_header()->mutable_clip()->set_bvh_text(ReadFileOrDie(path));
  text[0].mutable_header()->set_window_stride(3);
  const AnalyzeOutcome got = Analyze(*stub_, text);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  ExpectSameReport(got.report, Offline(LoadRaw(path), 3));
}

TEST_F(AnalyzeTest, ClipLargerThanOneMessage) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = Repeated(LoadRaw(BandaiClip("dataset-1_dance-short_normal_001.bvh")), 3);
  const size_t bytes = raw.values.size() * sizeof(double);
  ASSERT_GT(bytes, size_t{4} << 20) << "the clip must exceed one 4 MiB message";
  const AnalyzeOutcome got = Analyze(*stub_, AnalyzeRequestsFor(raw, 500));
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  ExpectSameReport(got.report, Offline(raw));
  EXPECT_EQ(got.report.source_frames(), 3 * 1901);
}

TEST_F(AnalyzeTest, ManyConcurrentCalls) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_walk_sad_002.bvh"));
  const AnalysisReport want = Offline(raw);
  const auto requests = AnalyzeRequestsFor(raw, 50);
  // 2 workers + 8 queue slots: 10 callers can always be admitted; 16
  // callers may be refused, and must then see RESOURCE_EXHAUSTED only.
  constexpr int kCalls = 16;
  std::vector<AnalyzeOutcome> outcomes(kCalls);
  std::vector<std::thread> threads;
  for (int i = 0; i < kCalls; ++i) {
    threads.emplace_back([&, i] { outcomes[i] = Analyze(*stub_, requests); });
  }
  for (std::thread& t : threads) t.join();
  int ok = 0;
  for (const AnalyzeOutcome& o : outcomes) {
    if (o.status.ok()) {
      ++ok;
      ExpectSameReport(o.report, want);
    } else {
      EXPECT_EQ(o.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
          << o.status.error_message();
    }
  }
  EXPECT_GE(ok, 10);
  // Every request id is distinct.
  std::set<std::string> ids;
  for (const AnalyzeOutcome& o : outcomes) ids.insert(o.request_id);
  EXPECT_EQ(ids.size(), static_cast<size_t>(kCalls));
}

TEST_F(AnalyzeTest, BusyPoolFailsFastWithResourceExhausted) {
  CIRCUMPLEX_REQUIRE_DATA();
  // Declared before the server: its worker reads the flag until the
  // server's destructor joins it, so the flag must outlive the server.
  std::atomic<bool> release{false};
  Server::Options options = TestOptions();
  options.workers = 1;
  options.queue_length = 0;
  auto busy = StartServer(options);
  ASSERT_NE(busy, nullptr);
  ASSERT_TRUE(busy->pool().TryPost([&] {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }));
  auto stub = MakeStub(busy->port());
  const auto start = std::chrono::steady_clock::now();
  const AnalyzeOutcome got =
      Analyze(*stub, AnalyzeRequestsFor(LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh")), 10));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  release = true;
  EXPECT_EQ(got.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(got.status.error_message().find("1 workers and 0 queue slots are busy"),
            std::string::npos)
      << got.status.error_message();
  EXPECT_LT(ms, 2000.0);
  // A program can tell a full queue from a limit, and when to come back.
  const ErrorDetails details = DecodeErrorDetails(got.status);
  EXPECT_EQ(details.reason, "QUEUE_FULL");
  EXPECT_EQ(details.domain, "circumplex.v1");
  EXPECT_DOUBLE_EQ(details.retry_delay_s, 0.2);
  EXPECT_TRUE(details.fields.empty());
}

TEST_F(AnalyzeTest, AnUploadingCallHoldsItsSlot) {
  CIRCUMPLEX_REQUIRE_DATA();
  // One place in all: a call still uploading its clip holds it, so a second
  // caller is refused before sending its frames, and buffered clips stay
  // bounded by workers + queue length.
  Server::Options options = TestOptions();
  options.workers = 1;
  options.queue_length = 0;
  auto server = StartServer(options);
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  const auto requests = AnalyzeRequestsFor(LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh")), 32);
  grpc::ClientContext first_context;
  pb::AnalyzeEmotionResponse first_report;
  auto first = stub->AnalyzeEmotion(&first_context, &first_report);
  ASSERT_TRUE(first->Write(requests[0]));
  ASSERT_TRUE(first->Write(requests[1]));
  const auto start = std::chrono::steady_clock::now();
  while (server->pool().pending() == 0 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const AnalyzeOutcome refused = Analyze(*stub, requests);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  for (size_t i = 2; i < requests.size(); ++i) ASSERT_TRUE(first->Write(requests[i]));
  first->WritesDone();
  EXPECT_TRUE(first->Finish().ok());
  ASSERT_GE(WaitForIdlePool(*server, std::chrono::seconds(5)).count(), 0);
  EXPECT_TRUE(Analyze(*stub, requests).status.ok());
}

TEST(AnalyzeUnavailable, BeforeTheModelIsLoaded) {
  auto server = StartServer(TestOptions(), /*with_model=*/false);
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  std::vector<pb::AnalyzeEmotionRequest> none(1);
  const AnalyzeOutcome got = Analyze(*stub, none);
  EXPECT_EQ(got.status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_NE(got.status.error_message().find("loading its model bundle"), std::string::npos);
  EXPECT_EQ(DecodeErrorDetails(got.status).reason, "MODEL_LOADING");
  EXPECT_DOUBLE_EQ(DecodeErrorDetails(got.status).retry_delay_s, 1.0);
  grpc::ClientContext context;
  pb::GetModelInfoResponse info;
  const grpc::Status model_info = stub->GetModelInfo(&context, pb::GetModelInfoRequest(), &info);
  EXPECT_EQ(model_info.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(DecodeErrorDetails(model_info).reason, "MODEL_LOADING");
}

TEST_F(AnalyzeTest, ModelInfoReportsBundleWordsAndLimits) {
  grpc::ClientContext context;
  pb::GetModelInfoResponse info;
  const grpc::Status status = stub_->GetModelInfo(&context, pb::GetModelInfoRequest(), &info);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(info.emotion_words_size(), 28);
  EXPECT_EQ(info.feature_schema_version(), TestModel()->feature_schema_version);
  EXPECT_EQ(info.training().num_clusters(), static_cast<int>(TestModel()->cluster_models.size()));
  EXPECT_EQ(info.emotions_size(), static_cast<int>(TestModel()->emotions.size()));
  EXPECT_EQ(info.limits().workers(), 2);
  EXPECT_EQ(info.limits().queue_length(), 8);
  EXPECT_EQ(info.limits().max_message_bytes(), 4 << 20);
  EXPECT_EQ(info.limits().max_frames(), server::RequestLimits{}.max_frames);
  EXPECT_EQ(info.bundle_hash(), "test");
  EXPECT_NE(info.server_version().find("circumplex-server"), std::string::npos);
}

TEST(ServerBundle, LoadsARealBundleFileAndRefusesAMissingOne) {
  const std::string path = ::testing::TempDir() + "/server_test.bundle";
  ASSERT_TRUE(SaveBundle(*TestModel(), path).ok());
  Server::Options options = TestOptions();
  options.start_without_model = false;
  options.bundle_path = path;
  auto server = Server::BuildAndStart(options);
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  auto stub = MakeStub((*server)->port());
  grpc::ClientContext context;
  pb::GetModelInfoResponse info;
  ASSERT_TRUE(stub->GetModelInfo(&context, pb::GetModelInfoRequest(), &info).ok());
  EXPECT_EQ(info.bundle_hash().rfind("fnv1a64:", 0), 0u) << info.bundle_hash();
  EXPECT_GT(info.bundle_bytes(), 0);

  options.bundle_path = ::testing::TempDir() + "/no_such.bundle";
  auto missing = Server::BuildAndStart(options);
  EXPECT_FALSE(missing.ok());
}

}  // namespace
}  // namespace circumplex::testing
