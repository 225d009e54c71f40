// Process-wide allocator settings for programs that run the engine.
//
// An analysis or a stylization allocates a few buffers of 0.1-10 MB (world
// positions, feature tracks) and frees them at the end of the call. With
// glibc's defaults those blocks are mmapped, or trimmed back to the kernel
// when freed, so every call pays first-touch page faults for all of them:
// on the virtualised 2-core machines here that was two thirds of the
// analysis time (7.9 ms against 2.6 ms CPU for a 680-frame clip). Keeping
// freed memory in the heap makes the next call reuse warm pages; the cost is
// that a process keeps up to its peak working set, which a long-running
// server does anyway.
//
// Call once at the start of main() (the server, the CLIs, the benchmarks);
// the engine libraries themselves never change process settings.
#ifndef CIRCUMPLEX_ENGINE_COMMON_ALLOCATOR_TUNING_H_
#define CIRCUMPLEX_ENGINE_COMMON_ALLOCATOR_TUNING_H_

namespace circumplex {

// Raises glibc's mmap and trim thresholds (64 MiB and 256 MiB) unless the
// environment variable CIRCUMPLEX_DEFAULT_MALLOC is set to 1 (to measure
// the difference) or GLIBC_TUNABLES already sets malloc parameters. Returns
// true when it changed the settings. Elsewhere than glibc it does nothing.
bool TuneAllocatorForEngine();

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_ALLOCATOR_TUNING_H_
