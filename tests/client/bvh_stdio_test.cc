// client/common/bvh_stdio.h in-process: "-" reads stdin through the
// engine's parser (same clip as the file, errors naming "<stdin>"), stdin
// is read against BvhLimits::max_bytes and reading stops one byte past it,
// and "-" as output writes the formatted clip to stdout.
#include "client/common/bvh_stdio.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/support/child_process.h"
#include "tests/support/test_data.h"

namespace circumplex::client {
namespace {

// Points file descriptor `target` (0 or 1) at `path` for the fixture's
// life, then restores it.
class RedirectedFd {
 public:
  RedirectedFd(int target, const std::string& path, int flags) : target_(target) {
    std::fflush(stdout);  // gtest's own output stays on the real stdout
    saved_ = ::dup(target);
    const int fd = ::open(path.c_str(), flags, 0600);
    EXPECT_GE(fd, 0) << path;
    ::dup2(fd, target);
    ::close(fd);
  }
  ~RedirectedFd() {
    std::fflush(stdout);
    ::dup2(saved_, target_);
    ::close(saved_);
  }

 private:
  int target_;
  int saved_;
};

TEST(BvhStdio, DashReadsStdinAsTheSameClipAsTheFile) {
  const std::string clip = testing::SampleClip();
  const auto from_file = ReadBvhFile(clip);
  ASSERT_TRUE(from_file.ok()) << from_file.status().ToString();
  RedirectedFd in(STDIN_FILENO, clip, O_RDONLY);
  const auto from_stdin = ReadBvhInput("-");
  ASSERT_TRUE(from_stdin.ok()) << from_stdin.status().ToString();
  EXPECT_EQ(from_stdin->num_frames, from_file->num_frames);
  EXPECT_EQ(from_stdin->skeleton.num_joints(), from_file->skeleton.num_joints());
  EXPECT_EQ(from_stdin->values, from_file->values);
  EXPECT_EQ(InputName("-"), "<stdin>");
  EXPECT_EQ(InputName(clip), clip);
}

TEST(BvhStdio, StdinErrorsNameStdin) {
  const std::string bad = testing::UniqueTempPath("stdin_bad") + ".bvh";
  testing::WriteWholeFile(bad, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n");
  RedirectedFd in(STDIN_FILENO, bad, O_RDONLY);
  const auto r = ReadBvhInput("-");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message().rfind("<stdin>:4: ", 0), 0u) << r.status().message();
}

// The sample clip's size is the limit: at it the clip reads, one byte under
// it the read fails with the limit in the message.
TEST(BvhStdio, StdinIsHeldToTheFileSizeLimit) {
  const std::string clip = testing::SampleClip();
  const size_t size = testing::ReadFileOrDie(clip).size();
  BvhLimits limits;
  limits.max_bytes = size;
  {
    RedirectedFd in(STDIN_FILENO, clip, O_RDONLY);
    EXPECT_TRUE(ReadBvhInput("-", limits).ok());
  }
  limits.max_bytes = size - 1;
  RedirectedFd in(STDIN_FILENO, clip, O_RDONLY);
  const auto r = ReadBvhInput("-", limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(r.status().message(),
            "<stdin>: input exceeds the limit of " + std::to_string(size - 1) + " bytes");
}

// A writer that never stops: the reader takes max_bytes + 1 bytes and
// fails, rather than buffering all it is sent.
TEST(BvhStdio, ReadingStopsOneBytePastTheLimit) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  constexpr size_t kLimit = 300'000;  // several pipe buffers
  constexpr size_t kSent = 3 * kLimit;
  std::thread writer([fd = fds[1]]() {
    const std::string block(4096, 'x');
    for (size_t sent = 0; sent < kSent; sent += block.size()) {
      if (::write(fd, block.data(), block.size()) < 0) break;
    }
    ::close(fd);
  });
  const auto r = ReadBoundedFd(fds[0], kLimit, "<stdin>");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  // What is left in the pipe is what the reader did not take.
  size_t rest = 0;
  char buf[65536];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) > 0;) rest += static_cast<size_t>(n);
  writer.join();
  ::close(fds[0]);
  const size_t sent = (kSent + 4095) / 4096 * 4096;
  EXPECT_EQ(sent - rest, kLimit + 1);
}

TEST(BvhStdio, DashWritesTheFormattedClipToStdout) {
  const auto raw = ReadBvhFile(testing::SampleClip());
  ASSERT_TRUE(raw.ok());
  const std::string out = testing::UniqueTempPath("stdout") + ".bvh";
  {
    RedirectedFd redirected(STDOUT_FILENO, out, O_WRONLY | O_CREAT | O_TRUNC);
    const Status s = WriteBvhOutput("-", *raw);
    EXPECT_TRUE(s.ok()) << s.ToString();
  }
  EXPECT_TRUE(testing::ReadWholeFile(out) == FormatBvh(*raw));
  EXPECT_EQ(OutputName("-"), "<stdout>");
}

}  // namespace
}  // namespace circumplex::client
