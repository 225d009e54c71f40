// ToGrpcStatus: code mapping, path scrubbing, message length cut.
#include "server/status.h"

#include <string>

#include <gtest/gtest.h>

namespace circumplex::server {
namespace {

TEST(StatusValidity, PathsNeverReachTheClient) {
  const grpc::Status s = ToGrpcStatus(
      InvalidArgumentError("/work/main/models/default.bundle: bad magic; see /etc/x/y.conf, ok"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "default.bundle: bad magic; see y.conf, ok");
  EXPECT_EQ(s.error_message().find("/work"), std::string::npos);
}

TEST(Status, ScrubKeepsNonPathsAndQuotedPaths) {
  EXPECT_EQ(ScrubPaths("frame 3 of 10/20 values"), "frame 3 of 10/20 values");
  EXPECT_EQ(ScrubPaths("a / b"), "a / b");
  EXPECT_EQ(ScrubPaths("file '/tmp/a/b.bvh' missing"), "file 'b.bvh' missing");
  EXPECT_EQ(ScrubPaths("/x"), "/x");  // one slash is not a path with folders
  EXPECT_EQ(ScrubPaths("(/usr/lib/libz.so)"), "(libz.so)");
  EXPECT_EQ(ScrubPaths("/a/b.bvh:12: expected"), "b.bvh:12: expected");
}

TEST(Status, MapsEveryCode) {
  EXPECT_TRUE(ToGrpcStatus(Status::Ok()).ok());
  EXPECT_EQ(ToGrpcCode(StatusCode::kCancelled), grpc::StatusCode::CANCELLED);
  EXPECT_EQ(ToGrpcCode(StatusCode::kInvalidArgument), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(ToGrpcCode(StatusCode::kDeadlineExceeded), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(ToGrpcCode(StatusCode::kNotFound), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ToGrpcCode(StatusCode::kFailedPrecondition), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(ToGrpcCode(StatusCode::kResourceExhausted), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(ToGrpcCode(StatusCode::kUnavailable), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(ToGrpcCode(StatusCode::kDataLoss), grpc::StatusCode::DATA_LOSS);
  EXPECT_EQ(ToGrpcCode(StatusCode::kInternal), grpc::StatusCode::INTERNAL);
}

TEST(Status, CutsLongMessagesToAboutOneKilobyte) {
  const grpc::Status s = ToGrpcStatus(InvalidArgumentError(std::string(5000, 'x')));
  EXPECT_EQ(s.error_message().size(), kMaxStatusMessageBytes);
  EXPECT_EQ(s.error_message().substr(s.error_message().size() - 3), "...");
  const std::string exact(kMaxStatusMessageBytes, 'y');
  EXPECT_EQ(ToGrpcStatus(InvalidArgumentError(exact)).error_message(), exact);
}

TEST(Status, CutNeverSplitsUtf8) {
  // "é" is two bytes; a cut at an odd byte would split one.
  std::string text;
  for (int i = 0; i < 600; ++i) text += "\xC3\xA9";
  const std::string cut = TruncateMessage(text, 10);
  EXPECT_LE(cut.size(), 10u);
  EXPECT_EQ(cut, "\xC3\xA9\xC3\xA9\xC3\xA9...");
}

}  // namespace
}  // namespace circumplex::server
