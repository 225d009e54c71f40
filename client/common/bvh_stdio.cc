#include "client/common/bvh_stdio.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <system_error>

namespace circumplex::client {
namespace {

// Pipe reads come in at most this much at a time; the string grows as
// bytes arrive, never ahead of them.
constexpr size_t kReadChunkBytes = size_t{64} << 10;

std::string ErrnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

}  // namespace

std::string InputName(const std::string& path) {
  return IsStdio(path) ? std::string(kStdinName) : path;
}

std::string OutputName(const std::string& path) {
  return IsStdio(path) ? std::string(kStdoutName) : path;
}

Result<std::string> ReadBoundedFd(int fd, size_t max_bytes, std::string_view name) {
  std::string text;
  // One byte past the limit tells "exactly at the limit" from "over it".
  const size_t stop_at = max_bytes + 1;
  while (text.size() < stop_at) {
    const size_t want = std::min(kReadChunkBytes, stop_at - text.size());
    const size_t have = text.size();
    text.resize(have + want);
    const ssize_t n = ::read(fd, text.data() + have, want);
    if (n < 0 && errno == EINTR) {
      text.resize(have);
      continue;
    }
    if (n < 0) {
      const int err = errno;
      return DataLossError("cannot read " + std::string(name) + ": " + ErrnoText(err));
    }
    text.resize(have + static_cast<size_t>(n));
    if (n == 0) return text;
  }
  return ResourceExhaustedError(std::string(name) + ": input exceeds the limit of " +
                                std::to_string(max_bytes) + " bytes");
}

Result<RawBvh> ReadBvhInput(const std::string& path, const BvhLimits& limits) {
  if (!IsStdio(path)) return ReadBvhFile(path, limits);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string text,
                              ReadBoundedFd(STDIN_FILENO, limits.max_bytes, kStdinName));
  return ParseBvh(text, kStdinName, limits);
}

Status WriteBvhOutput(const std::string& path, const RawBvh& raw) {
  if (!IsStdio(path)) return WriteBvhFile(path, raw);
  const std::string text = FormatBvh(raw);
  // Straight to the descriptor, after anything stdio still holds for it, so
  // the clip is whole on stdout and a failed write is seen here.
  std::fflush(stdout);
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(STDOUT_FILENO, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      return Status(StatusCode::kUnavailable,
                    "cannot write the BVH to " + std::string(kStdoutName) + ": " + ErrnoText(err));
    }
    written += static_cast<size_t>(n);
  }
  return Status::Ok();
}

}  // namespace circumplex::client
