// ToGrpcStatus: code mapping, path scrubbing, message length cut, and the
// google.rpc details every failure carries.
#include "server/status.h"

#include <string>

#include <gtest/gtest.h>

#include "tests/support/error_details.h"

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
  EXPECT_EQ(ToGrpcCode(StatusCode::kOutOfRange), grpc::StatusCode::OUT_OF_RANGE);
}

TEST(StatusDetails, EveryFailureHasOneReasonInTheDomain) {
  for (const Status& s : {InvalidArgumentError("x"), OutOfRangeError("x"), NotFoundError("x"),
                          FailedPreconditionError("x"), ResourceExhaustedError("x"),
                          CancelledError("x"), DeadlineExceededError("x"), DataLossError("x"),
                          InternalError("x"), Status(StatusCode::kUnavailable, "x")}) {
    const testing::ErrorDetails d = testing::DecodeErrorDetails(ToGrpcStatus(s));
    ASSERT_TRUE(d.present) << s.ToString();
    EXPECT_EQ(d.code, static_cast<int>(ToGrpcCode(s.code())));
    EXPECT_EQ(d.error_infos, 1);
    EXPECT_EQ(d.domain, "circumplex.v1");
    EXPECT_FALSE(d.reason.empty()) << s.ToString();
  }
  EXPECT_FALSE(testing::DecodeErrorDetails(ToGrpcStatus(Status::Ok())).present);
}

TEST(StatusDetails, TheFieldIsTheStatusFieldElseTheMessagesLeadingRequestPath) {
  EXPECT_EQ(FieldFor(InvalidArgumentError("header.clip.skeleton.joints[3].offset is not finite")),
            "header.clip.skeleton.joints[3].offset");
  EXPECT_EQ(FieldFor(InvalidArgumentError("header.clip: set either skeleton")), "header.clip");
  EXPECT_EQ(FieldFor(InvalidArgumentError("header.strength must be in [0, 2], got 3")),
            "header.strength");
  // Not a request path: no field rather than a wrong one.
  EXPECT_EQ(FieldFor(InvalidArgumentError("cannot measure a body")), "");
  EXPECT_EQ(FieldFor(InvalidArgumentError("headers are wrong")), "");
  EXPECT_EQ(
      FieldFor(InvalidArgumentError("frames (batch 2).values: frame 9").WithField("frames.values")),
      "frames.values");
  const testing::ErrorDetails d = testing::DecodeErrorDetails(
      ToGrpcStatus(InvalidArgumentError("header.strength must be in [0, 2], got 3")));
  EXPECT_EQ(d.reason, "INVALID_FIELD");
  EXPECT_EQ(d.fields, std::vector<std::string>{"header.strength"});
  // Only INVALID_ARGUMENT and OUT_OF_RANGE name a field.
  EXPECT_TRUE(testing::DecodeErrorDetails(
                  ToGrpcStatus(FailedPreconditionError("header.clip cannot be processed")))
                  .fields.empty());
}

TEST(StatusDetails, TransientReasonsSuggestARetryAndPermanentOnesDoNot) {
  const auto retry = [](ErrorReason reason) {
    return testing::DecodeErrorDetails(
               ToGrpcStatus(ResourceExhaustedError("busy").WithReason(reason)))
        .retry_delay_s;
  };
  EXPECT_DOUBLE_EQ(retry(ErrorReason::kQueueFull), 0.2);
  EXPECT_DOUBLE_EQ(retry(ErrorReason::kMemoryBudgetFull), 0.5);
  EXPECT_DOUBLE_EQ(retry(ErrorReason::kClientShareFull), 0.5);
  EXPECT_DOUBLE_EQ(retry(ErrorReason::kModelLoading), 1.0);
  EXPECT_LT(retry(ErrorReason::kClipTooLong), 0);
  EXPECT_LT(retry(ErrorReason::kClipTooLarge), 0);
  EXPECT_LT(retry(ErrorReason::kMissingBodyPart), 0);
}

TEST(StatusDetails, MissingBodyPartsBecomePreconditionViolations) {
  const Status engine = NotFoundError("cannot find left_hand, right_hand (no hand)")
                            .WithReason(ErrorReason::kMissingBodyPart)
                            .WithSubjects({{"left_hand", "no hand"}, {"right_hand", "no hand"}});
  // Rephrasing (as the server does for engine errors) keeps the details.
  const Status client = engine.Rephrased(StatusCode::kFailedPrecondition, "cannot be processed");
  const grpc::Status s = ToGrpcStatus(client);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  const testing::ErrorDetails d = testing::DecodeErrorDetails(s);
  EXPECT_EQ(d.reason, "MISSING_BODY_PART");
  EXPECT_EQ(d.subjects, (std::vector<std::string>{"left_hand", "right_hand"}));
  EXPECT_EQ(d.subject_types, (std::vector<std::string>{"BODY_PART", "BODY_PART"}));
}

TEST(StatusDetails, DetailsCarryTheScrubbedMessage) {
  const grpc::Status s = ToGrpcStatus(InvalidArgumentError("/srv/secret/a.bvh:3: bad"));
  google::rpc::Status details;
  ASSERT_TRUE(grpc::ExtractErrorDetails(s, &details).ok());
  EXPECT_EQ(details.message(), "a.bvh:3: bad");
  EXPECT_EQ(details.message(), s.error_message());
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
