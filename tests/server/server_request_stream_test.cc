// request_stream.h, the per-message checks the reactors and the request
// validation fuzzer share, driven by the fuzzer's own seed corpus
// (fuzz/corpus/request_validation/, framed as the fuzzer reads it): the
// seeds named valid must give a clip, every other seed a clear refusal.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/request_stream.h"
#include "tests/server/server_child.h"

namespace circumplex::testing {
namespace {

namespace pb = ::circumplex::v1;

// Byte 0 picks the RPC; then 2-byte little-endian lengths and messages.
struct Seed {
  bool stylize = false;
  std::vector<std::string> messages;
};

Seed ReadSeed(const std::string& name) {
  const std::string bytes = ReadWholeFile(SourceDir() + "/fuzz/corpus/request_validation/" + name);
  Seed seed;
  EXPECT_FALSE(bytes.empty()) << name;
  if (bytes.empty()) return seed;
  seed.stylize = static_cast<uint8_t>(bytes[0]) % 2 == 1;
  size_t at = 1;
  while (at + 2 <= bytes.size()) {
    const size_t n = static_cast<uint8_t>(bytes[at]) | (static_cast<uint8_t>(bytes[at + 1]) << 8);
    at += 2;
    seed.messages.push_back(bytes.substr(at, n));
    at += n;
  }
  return seed;
}

template <class Upload, class Request>
Status RunSeed(const Seed& seed, int* frames) {
  Upload upload{server::RequestLimits{}};
  for (const std::string& m : seed.messages) {
    Request request;
    if (!request.ParseFromString(m)) return InvalidArgumentError("unparsable seed message");
    bool was_header = false;
    CIRCUMPLEX_RETURN_IF_ERROR(upload.Accept(request, &was_header));
  }
  auto clip = upload.Finish();
  if (!clip.ok()) return clip.status();
  *frames = clip->raw.num_frames;
  return Status::Ok();
}

Status RunNamedSeed(const std::string& name, int* frames) {
  const Seed seed = ReadSeed(name);
  return seed.stylize ? RunSeed<server::StylizeUpload, pb::StylizeRequest>(seed, frames)
                      : RunSeed<server::AnalyzeUpload, pb::AnalyzeEmotionRequest>(seed, frames);
}

TEST(RequestStream, ValidSeedsGiveTheirClips) {
  for (const auto& [name, frames] :
       std::vector<std::pair<std::string, int>>{{"analyze_valid_two_batches", 3},
                                                {"analyze_bvh_text", 2},
                                                {"stylize_valid_word", 3},
                                                {"stylize_point_one_frame", 1}}) {
    int got = -1;
    const Status status = RunNamedSeed(name, &got);
    EXPECT_TRUE(status.ok()) << name << ": " << status.ToString();
    EXPECT_EQ(got, frames) << name;
  }
}

TEST(RequestStream, BadSeedsAreRefusedSayingWhy) {
  for (const auto& [name, words] : std::vector<std::pair<std::string, std::string>>{
           {"analyze_frames_before_header", "first message must be the header"},
           {"analyze_missing_last_batch", "frame"},
           {"analyze_batch_out_of_order", "first_frame"},
           {"analyze_second_header", "a second header"},
           {"stylize_too_many_frames", "frame"},
           {"empty_messages", "first message must be the header"}}) {
    int frames = -1;
    const Status status = RunNamedSeed(name, &frames);
    ASSERT_FALSE(status.ok()) << name;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << name << ": " << status.ToString();
    EXPECT_NE(status.message().find(words), std::string::npos) << name << ": " << status.ToString();
  }
}

}  // namespace
}  // namespace circumplex::testing
