// Inputs the benchmarks share: where the shared data lives, and a clip
// stretched to a given length.
#ifndef CIRCUMPLEX_BENCH_SUPPORT_BENCH_DATA_H_
#define CIRCUMPLEX_BENCH_SUPPORT_BENCH_DATA_H_

#include <string>

#include "engine/motion/clip.h"

namespace circumplex::bench {

// CIRCUMPLEX_DATA_DIR when set (and not empty), else the build's default
// (../shared/data).
std::string DataDir();

// The clip's frames repeated until there are `frames` of them (same
// skeleton and frame time).
Clip Tiled(const Clip& clip, int frames);

}  // namespace circumplex::bench

#endif  // CIRCUMPLEX_BENCH_SUPPORT_BENCH_DATA_H_
