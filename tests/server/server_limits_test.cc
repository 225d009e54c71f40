// Limits a stranger controls beyond the per-clip ones: a stream that opens
// and sends nothing (or stalls mid-upload) is closed with DEADLINE_EXCEEDED
// naming the idle limit, and frees its worker place; a steady upload longer
// than the limit is not; one connection cannot open more streams than
// --max-concurrent-streams.
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/server/server_test_util.h"
#include "tests/support/error_details.h"

namespace circumplex::testing {
namespace {

Server::Options IdleOptions(int64_t idle_ms) {
  Server::Options o = TestOptions();
  o.stream_idle_timeout_ms = idle_ms;
  return o;
}

TEST(ServerLimits, AnalyzeStreamThatSendsNothingIsClosed) {
  auto server = StartServer(IdleOptions(300));
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  pb::AnalyzeEmotionResponse report;
  const auto start = std::chrono::steady_clock::now();
  auto writer = stub->AnalyzeEmotion(&context, &report);
  const grpc::Status status = writer->Finish();  // no message, no half-close
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_NE(status.error_message().find("300 ms"), std::string::npos) << status.error_message();
  EXPECT_NE(status.error_message().find("idle"), std::string::npos) << status.error_message();
  EXPECT_EQ(DecodeErrorDetails(status).reason, "STREAM_IDLE");
  // Long before the client's own deadline (generous bound).
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

TEST(ServerLimits, StalledUploadIsClosedAndItsWorkerPlaceFreed) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto server = StartServer(IdleOptions(300));
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const auto requests = AnalyzeRequestsFor(raw, 32);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  pb::AnalyzeEmotionResponse report;
  auto writer = stub->AnalyzeEmotion(&context, &report);
  ASSERT_TRUE(writer->Write(requests[0]));  // the header claims a place
  ASSERT_TRUE(writer->Write(requests[1]));
  const grpc::Status status = writer->Finish();  // then silence
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_NE(status.error_message().find("after 32 frames"), std::string::npos)
      << status.error_message();
  EXPECT_GE(WaitForIdlePool(*server, std::chrono::seconds(10)).count(), 0);
}

TEST(ServerLimits, StylizeStreamThatSendsNothingIsClosed) {
  auto server = StartServer(IdleOptions(300));
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = stub->Stylize(&context);
  pb::StylizeResponse response;
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_NE(status.error_message().find("idle"), std::string::npos) << status.error_message();
}

TEST(ServerLimits, SteadyUploadLongerThanTheIdleLimitSucceeds) {
  CIRCUMPLEX_REQUIRE_DATA();
  auto server = StartServer(IdleOptions(1000));
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  const RawBvh raw = LoadRaw(BandaiClip("dataset-1_bow_active_001.bvh"));
  const auto requests = AnalyzeRequestsFor(raw, 16);  // header + 8 batches
  ASSERT_GE(requests.size(), 8u);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  pb::AnalyzeEmotionResponse report;
  auto writer = stub->AnalyzeEmotion(&context, &report);
  for (const auto& r : requests) {
    ASSERT_TRUE(writer->Write(r));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // each pause well inside
  }
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
}

TEST(ServerLimits, ZeroIdleTimeoutMeansNoLimit) {
  auto server = StartServer(IdleOptions(0));
  ASSERT_NE(server, nullptr);
  auto stub = MakeStub(server->port());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(800));
  pb::AnalyzeEmotionResponse report;
  auto writer = stub->AnalyzeEmotion(&context, &report);
  // Only the client's deadline ends it.
  EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST(ServerLimits, OneConnectionCannotOpenMoreThanMaxConcurrentStreams) {
  Server::Options o = TestOptions();
  o.max_concurrent_streams = 1;
  auto server = StartServer(o);
  ASSERT_NE(server, nullptr);
  auto channel = Connect(server->port());
  auto stub = pb::StylizerService::NewStub(channel);
  // Stream 1 stays open (nothing sent, no half-close).
  grpc::ClientContext held;
  pb::AnalyzeEmotionResponse held_report;
  auto holder = stub->AnalyzeEmotion(&held, &held_report);
  // Let stream 1 reach the server before asking for a second.
  ASSERT_TRUE(
      channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10)));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  auto info = [](pb::StylizerService::Stub& s, std::chrono::milliseconds timeout) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + timeout);
    pb::GetModelInfoResponse reply;
    return s.GetModelInfo(&context, pb::GetModelInfoRequest(), &reply);
  };
  // A second stream on the same connection waits for a free one.
  EXPECT_EQ(info(*stub, std::chrono::milliseconds(1000)).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  // Another connection is not affected.
  grpc::ChannelArguments args;
  args.SetInt("circumplex.test_second_connection", 1);
  auto other = pb::StylizerService::NewStub(grpc::CreateCustomChannel(
      "127.0.0.1:" + std::to_string(server->port()), grpc::InsecureChannelCredentials(), args));
  EXPECT_TRUE(info(*other, std::chrono::seconds(10)).ok());
  // Once stream 1 ends, the connection takes a new one.
  held.TryCancel();
  holder->Finish();
  EXPECT_TRUE(info(*stub, std::chrono::seconds(10)).ok());
}

TEST(ServerLimits, BadLimitOptionsAreRefused) {
  Server::Options o = TestOptions();
  o.max_concurrent_streams = 0;
  EXPECT_FALSE(Server::BuildAndStart(o).ok());
  o = TestOptions();
  o.stream_idle_timeout_ms = -1;
  EXPECT_FALSE(Server::BuildAndStart(o).ok());
}

}  // namespace
}  // namespace circumplex::testing
