// Stylize through the generated stubs: output equal to the offline engine's,
// progress while working, BVH text replies, and cancellation and deadlines
// that stop the engine and free its worker.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/synthesis/stylize.h"
#include "tests/server/server_test_util.h"
#include "tests/support/error_details.h"
#include "tests/support/time_scale.h"

namespace circumplex::testing {
namespace {

pb::StylizeHeader WordTarget(const std::string& word) {
  pb::StylizeHeader h;
  h.set_target_word(word);
  return h;
}

class StylizeTest : public ServerStubTest {};

TEST_F(StylizeTest, StreamedResultEqualsOfflineEngine) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_walk_sad_002.bvh"));
  pb::StylizeHeader header = WordTarget("happy");
  header.set_strength(1.0);
  header.set_output_frames_per_batch(40);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(10));
  const StylizeOutcome got = RunStylize(*stub_, StylizeRequestsFor(raw, 25, header), &context);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();

  auto clip = BuildClip(raw);
  ASSERT_TRUE(clip.ok());
  StylizeOptions options;
  options.target = WordPoint(*FindWord("happy"));
  auto want = Stylize(*TestModel(), *clip, options);
  ASSERT_TRUE(want.ok()) << want.status().ToString();
  const RawBvh want_raw = ClipToRawBvh(want->clip, &raw);

  // Shape: progress first, then one header, the batches, one summary.
  ASSERT_EQ(got.headers.size(), 1u);
  ASSERT_EQ(got.summaries.size(), 1u);
  EXPECT_FALSE(got.progress.empty());
  double last = -1;
  for (const pb::Progress& p : got.progress) {
    EXPECT_GE(p.fraction(), last);
    EXPECT_NE(p.stage(), pb::STAGE_UNSPECIFIED);
    last = p.fraction();
  }
  const pb::ClipHeader& out = got.headers[0].clip();
  EXPECT_EQ(out.clip_id(), "stylize-clip");
  EXPECT_EQ(out.frame_time_s(), raw.frame_time_s);
  EXPECT_EQ(out.num_frames(), want_raw.num_frames);
  auto skeleton = server::SkeletonFromProto(out.skeleton(), Skeleton::kMaxJoints, "out");
  ASSERT_TRUE(skeleton.ok());
  EXPECT_EQ(skeleton->num_channels(), raw.skeleton.num_channels());
  std::vector<double> values;
  int next = 0;
  for (const pb::FrameBatch& b : got.batches) {
    EXPECT_EQ(b.first_frame(), next);
    EXPECT_LE(b.values_size(), 40 * raw.skeleton.num_channels());
    next += b.values_size() / raw.skeleton.num_channels();
    values.insert(values.end(), b.values().begin(), b.values().end());
  }
  ASSERT_EQ(values.size(), want_raw.values.size());
  for (size_t i = 0; i < values.size(); ++i) ASSERT_NEAR(values[i], want_raw.values[i], 1e-6) << i;
  const pb::StylizeSummary& s = got.summaries[0];
  EXPECT_NEAR(s.achieved().valence(), want->achieved.valence, 1e-6);
  EXPECT_NEAR(s.achieved().arousal(), want->achieved.arousal, 1e-6);
  EXPECT_NEAR(s.input().valence(), want->input.valence, 1e-9);
  EXPECT_EQ(s.target_word(), "happy");
  EXPECT_GT(s.seconds().total_s(), 0.0);
  EXPECT_EQ(s.keyframes(), want->diagnostics.keyframes);
  EXPECT_EQ(s.tempo(), want->diagnostics.tempo);
  EXPECT_EQ(s.passes(), want->diagnostics.passes);
  ASSERT_EQ(s.pass_tempos_size(), static_cast<int>(want->diagnostics.pass_tempos.size()));
  for (int i = 0; i < s.pass_tempos_size(); ++i) {
    EXPECT_EQ(s.pass_tempos(i), want->diagnostics.pass_tempos[i]);
  }
  EXPECT_NEAR(s.output_duration_s(), got.headers[0].duration_s(), 1e-9);
  EXPECT_EQ(server_->pool().pending(), 0);
}

TEST_F(StylizeTest, BvhTextReply) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  pb::StylizeHeader header;
  header.mutable_target_point()->set_valence(-0.6);
  header.mutable_target_point()->set_arousal(0.6);
  header.set_return_bvh_text(true);
  grpc::ClientContext context;
  const StylizeOutcome got = RunStylize(*stub_, StylizeRequestsFor(raw, 64, header), &context);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  ASSERT_EQ(got.headers.size(), 1u);
  EXPECT_TRUE(got.batches.empty());
  auto parsed = ParseBvh(got.headers[0].clip().bvh_text(), "reply");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->skeleton.num_joints(), raw.skeleton.num_joints());
  EXPECT_GT(parsed->num_frames, 1);
  // With bvh_text the file gives frame time and count; the header's are 0.
  EXPECT_EQ(got.headers[0].clip().num_frames(), 0);
  EXPECT_NEAR(got.headers[0].duration_s(), (parsed->num_frames - 1) * parsed->frame_time_s, 1e-6);
  ASSERT_EQ(got.summaries.size(), 1u);
}

// Humanoid overrides on the uploaded clip reach the engine (a rig whose
// hand names defeat matching is edited) and come back on the reply's clip.
TEST_F(StylizeTest, HumanoidOverridesReachTheEngineAndComeBack) {
  CIRCUMPLEX_REQUIRE_DATA();
  std::string text = ReadFileOrDie(BandaiClip("dataset-1_bow_normal_001.bvh"));
  const size_t at = text.find("JOINT Hand_L");
  ASSERT_NE(at, std::string::npos);
  text.replace(at + 6, 6, "Paw_L");
  Result<RawBvh> raw = ParseBvh(text, "paw.bvh");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  pb::StylizeHeader header = WordTarget("sad");
  std::vector<pb::StylizeRequest> requests = StylizeRequestsFor(*raw, 64, header);
  {
    grpc::ClientContext context;
    const StylizeOutcome unmapped = RunStylize(*stub_, requests, &context);
    EXPECT_EQ(unmapped.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
        << unmapped.status.error_message();
    EXPECT_NE(unmapped.status.error_message().find("left_hand"), std::string::npos)
        << unmapped.status.error_message();
  }
  pb::HumanoidOverride* o = requests[0].mutable_header()->mutable_clip()->add_humanoid_overrides();
  o->set_body_part("left_hand");
  o->set_joint("Paw_L");
  grpc::ClientContext context;
  const StylizeOutcome got = RunStylize(*stub_, requests, &context);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  ASSERT_EQ(got.headers.size(), 1u);
  ASSERT_EQ(got.headers[0].clip().humanoid_overrides_size(), 1);
  EXPECT_EQ(got.headers[0].clip().humanoid_overrides(0).body_part(), "left_hand");
  EXPECT_EQ(got.headers[0].clip().humanoid_overrides(0).joint(), "Paw_L");
  ASSERT_EQ(got.summaries.size(), 1u);
  EXPECT_GT(got.summaries[0].edited_keyframes(), 0);
}

// The closed-loop and tempo fields reach the engine: one pass, the
// duration kept.
TEST_F(StylizeTest, OnePassAndKeptTempo) {
  CIRCUMPLEX_REQUIRE_DATA();
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_normal_001.bvh"));
  pb::StylizeHeader header = WordTarget("sad");
  header.set_max_passes(1);
  header.set_edit_tempo(false);
  grpc::ClientContext context;
  const StylizeOutcome got = RunStylize(*stub_, StylizeRequestsFor(raw, 64, header), &context);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  ASSERT_EQ(got.summaries.size(), 1u);
  const pb::StylizeSummary& s = got.summaries[0];
  EXPECT_EQ(s.passes(), 1);
  EXPECT_EQ(s.tempo(), 1.0);
  ASSERT_EQ(s.pass_tempos_size(), 1);
  EXPECT_EQ(got.headers[0].clip().num_frames(), raw.num_frames);
  EXPECT_GT(s.edited_keyframes(), 0);
}

// A long job: the longest clip, a keyframe at every 30 Hz frame.
std::vector<pb::StylizeRequest> LongJob() {
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_dance-short_normal_001.bvh"));
  pb::StylizeHeader header = WordTarget("afraid");
  header.set_keyframe_stride(1);
  header.set_max_solver_iterations(200);
  return StylizeRequestsFor(raw, 200, header);
}

TEST_F(StylizeTest, ClientCancelStopsTheEngineAndFreesTheWorker) {
  CIRCUMPLEX_REQUIRE_DATA();
  grpc::ClientContext context;
  auto stream = stub_->Stylize(&context);
  for (const pb::StylizeRequest& r : LongJob()) ASSERT_TRUE(stream->Write(r));
  stream->WritesDone();
  // Wait until the engine reports progress: it is mid-optimisation.
  pb::StylizeResponse response;
  bool working = false;
  while (stream->Read(&response)) {
    if (response.has_progress() && response.progress().stage() >= pb::STAGE_RULES) {
      working = true;
      break;
    }
  }
  ASSERT_TRUE(working) << "the engine finished or failed before it could be cancelled";
  ASSERT_EQ(server_->pool().pending(), 1);
  context.TryCancel();
  const auto freed = WaitForIdlePool(*server_, std::chrono::seconds(5));
  while (stream->Read(&response)) {
  }
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  ASSERT_GE(freed.count(), 0) << "the worker was not freed";
  std::printf("cancel -> worker free: %lld ms\n", static_cast<long long>(freed.count()));
  // 50 ms is the target; the bound leaves room for a loaded 2-core machine.
  EXPECT_LT(freed.count(), 200);
}

TEST_F(StylizeTest, DeadlineStopsTheEngineAndFreesTheWorker) {
  CIRCUMPLEX_REQUIRE_DATA();
  grpc::ClientContext context;
  // Well under the job's length (about 1 s on this machine at stride 1).
  constexpr int kDeadlineMs = 300;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(kDeadlineMs));
  const auto start = std::chrono::steady_clock::now();
  const StylizeOutcome got = RunStylize(*stub_, LongJob(), &context);
  EXPECT_EQ(got.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED)
      << got.status.error_message();
  EXPECT_TRUE(got.summaries.empty());
  const auto freed = WaitForIdlePool(*server_, std::chrono::seconds(5));
  ASSERT_GE(freed.count(), 0);
  const double total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("deadline %d ms -> worker free after %.0f ms\n", kDeadlineMs, total_ms);
  EXPECT_LT(total_ms, kDeadlineMs + 300 * testing::kTimeScale);
}

TEST_F(StylizeTest, ServerDefaultDeadlineAppliesWhenTheClientSetsNone) {
  CIRCUMPLEX_REQUIRE_DATA();
  Server::Options options = TestOptions();
  options.default_deadline_ms = 300;
  auto server = StartServer(options);
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  grpc::ClientContext context;  // no deadline
  const StylizeOutcome got = RunStylize(*stub, LongJob(), &context);
  EXPECT_EQ(got.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED)
      << got.status.error_message();
  EXPECT_NE(got.status.error_message().find("deadline passed"), std::string::npos);
  EXPECT_EQ(DecodeErrorDetails(got.status).reason, "DEADLINE_EXCEEDED");
}

}  // namespace
}  // namespace circumplex::testing
