// Hot reload in-process (Server::ReloadBundle, what SIGHUP and --watch
// call): a bad bundle is refused and the old model keeps serving; a good
// one is swapped in atomically while a call that started on the old model
// finishes on it.
#include <string>

#include <gtest/gtest.h>

#include "engine/model/manifest.h"
#include "tests/server/health_probe.h"
#include "tests/server/server_child.h"
#include "tests/server/server_test_util.h"

namespace circumplex::testing {
namespace {

std::string HashOf(const std::string& path) { return FormatHash(Fnv1a64(ReadWholeFile(path))); }

TEST(ServerReload, BadBundleIsRefusedGoodOneSwappedCallsInFlightKeepTheirModel) {
  CIRCUMPLEX_REQUIRE_DATA();
  const std::string dir = MakeTempDir("reload");
  const std::string path = dir + "/serving.bundle";
  ASSERT_TRUE(SaveBundle(*TestModel(), path).ok());
  const std::string tiny = dir + "/tiny.bundle";
  ASSERT_TRUE(SaveBundle(TinyModel(), tiny).ok());
  const std::string old_hash = HashOf(path);
  Server::Options o = TestOptions();
  o.start_without_model = false;
  o.bundle_path = path;
  auto server = StartServer(o, /*with_model=*/false);
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  ASSERT_EQ(server->service().model()->bundle.hash, old_hash);

  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_walk_sad_002.bvh"));
  const AnalyzeOutcome reference = Analyze(*stub, AnalyzeRequestsFor(raw, 32));
  ASSERT_TRUE(reference.status.ok()) << reference.status.error_message();

  // Garbage, then a truncated bundle: both refused, nothing changes.
  WriteWholeFile(path, "garbage");
  EXPECT_FALSE(server->ReloadBundle().ok());
  const std::string good = ReadWholeFile(tiny);
  WriteWholeFile(path, good.substr(0, good.size() / 2));
  const Status truncated = server->ReloadBundle();
  EXPECT_FALSE(truncated.ok());
  EXPECT_NE(truncated.message().find("serving.bundle"), std::string::npos) << truncated.ToString();
  EXPECT_EQ(server->service().model()->bundle.hash, old_hash);
  EXPECT_EQ(ProbeHealth(Connect(server->port()), server::ServiceName()), 1);

  // A call that starts on the old model, then the swap, then its end.
  const auto requests = AnalyzeRequestsFor(raw, 32);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  pb::AnalyzeEmotionResponse in_flight;
  auto writer = stub->AnalyzeEmotion(&context, &in_flight);
  ASSERT_TRUE(writer->Write(requests[0]));
  ASSERT_TRUE(writer->Write(requests[1]));
  // The header must have reached the reactor (which copied the model).
  for (int i = 0; i < 1000 && server->pool().pending() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(server->pool().pending(), 1);
  WriteWholeFile(path, good);
  ASSERT_TRUE(server->ReloadBundle().ok());
  EXPECT_EQ(server->service().model()->bundle.hash, HashOf(tiny));
  for (size_t i = 2; i < requests.size(); ++i) ASSERT_TRUE(writer->Write(requests[i]));
  writer->WritesDone();
  ASSERT_TRUE(writer->Finish().ok());
  // Same model, same clip: the same answer as before the swap.
  EXPECT_EQ(in_flight.point().valence(), reference.report.point().valence());
  EXPECT_EQ(in_flight.point().arousal(), reference.report.point().arousal());
  // New calls use the new bundle.
  grpc::ClientContext info_context;
  pb::GetModelInfoResponse info;
  ASSERT_TRUE(stub->GetModelInfo(&info_context, pb::GetModelInfoRequest(), &info).ok());
  EXPECT_EQ(info.bundle_hash(), HashOf(tiny));

  std::string status_line;
  server::Metrics& m = server->metrics();
  const std::string text = m.Render(&server->pool());
  EXPECT_EQ(MetricValue(text, "circumplex_bundle_reloads_total{result=\"failed\"}"), 2);
  EXPECT_EQ(MetricValue(text, "circumplex_bundle_reloads_total{result=\"ok\"}"), 1);
  EXPECT_EQ(MetricValue(text, "circumplex_bundle_info{hash=\"" + HashOf(tiny) + "\""), 1) << text;
}

}  // namespace
}  // namespace circumplex::testing
