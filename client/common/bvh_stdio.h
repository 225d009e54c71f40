// "-" as a BVH path for the command-line tools: read the clip from stdin,
// write the result to stdout, so `circumplex stylize - --to sad -o - < a.bvh
// > b.bvh` works in a pipe. Any other path is a file, read and written as
// the engine does (ReadBvhFile, WriteBvhFile).
//
// stdin goes through the engine's own parser (ParseBvh), so a piped clip is
// refused or accepted exactly as the same file would be, with the same
// "<source>:<line>: ..." messages, the source being "<stdin>". It is read
// against the same byte limit as a file (BvhLimits::max_bytes), but since a
// pipe has no size to check first, reading stops one byte past the limit
// and fails then, rather than buffering whatever the writer sends.
#ifndef CIRCUMPLEX_CLIENT_COMMON_BVH_STDIO_H_
#define CIRCUMPLEX_CLIENT_COMMON_BVH_STDIO_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "engine/common/status.h"
#include "engine/motion/bvh.h"

namespace circumplex::client {

// The path that means stdin (as input) or stdout (as output).
constexpr std::string_view kStdioPath = "-";
// How messages name stdin and stdout.
constexpr std::string_view kStdinName = "<stdin>";
constexpr std::string_view kStdoutName = "<stdout>";

inline bool IsStdio(std::string_view path) { return path == kStdioPath; }
// `path`, or "<stdin>" for "-": what messages call an input.
std::string InputName(const std::string& path);
// `path`, or "<stdout>" for "-": what messages call an output.
std::string OutputName(const std::string& path);

// All of file descriptor `fd` up to end of input, at most `max_bytes`; past
// that a kResourceExhausted error naming `name` and the limit, having read
// only max_bytes + 1 bytes. A read error is kDataLoss.
Result<std::string> ReadBoundedFd(int fd, size_t max_bytes, std::string_view name);

// Reads and parses the BVH at `path` ("-": stdin).
Result<RawBvh> ReadBvhInput(const std::string& path, const BvhLimits& limits = {});

// FormatBvh(raw) to `path` ("-": stdout, flushed, and checked so a closed
// pipe or a full disk is an error rather than a truncated clip).
Status WriteBvhOutput(const std::string& path, const RawBvh& raw);

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_BVH_STDIO_H_
