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

#include <cstdint>

namespace circumplex {

// Raises glibc's mmap and trim thresholds (64 MiB and 256 MiB) unless the
// environment variable CIRCUMPLEX_DEFAULT_MALLOC is set to 1 (to measure
// the difference) or GLIBC_TUNABLES already sets malloc parameters. Returns
// true when it changed the settings. Elsewhere than glibc it does nothing.
bool TuneAllocatorForEngine();

// Caps the number of glibc malloc arenas at `arenas` (M_ARENA_MAX); 0
// leaves glibc's default (8 per core). Each thread that meets contention
// gets its own arena, and with the thresholds above every arena keeps its
// own peak: a server whose gRPC and worker threads take turns with the
// requests' buffers grows by arena. Measured on the soak's mixed load (8
// streams, 2 workers, 2 cores): with the default arenas VmRSS went 116 MB
// at 30 s to 125 MB at 125 s and still climbing; with one arena it held at
// 91 MB (+1.2% from 10 s to 95 s); glibc's defaults without the tuning
// above swung between 85 and 96 MB. Call before the program starts
// threads. Skipped, returning false, when `arenas` is 0, outside glibc,
// under CIRCUMPLEX_DEFAULT_MALLOC=1 or when GLIBC_TUNABLES sets malloc
// parameters.
bool LimitAllocatorArenas(int arenas);

// Returns the free memory of every arena to the kernel (malloc_trim(0)):
// resident memory drops to the live heap, and the next use of those pages
// faults them in again. For a server that has gone idle
// (server/idle_memory_trimmer.h). Elsewhere than glibc it does nothing.
void ReleaseFreeMemory();

// Bytes the program holds in live heap blocks (glibc's mallinfo2: in-use
// chunks of every arena plus mmapped blocks); -1 where unknown. Unlike the
// resident set it does not count free memory the allocator keeps, so it
// shows a leak apart from fragmentation.
int64_t HeapBytesInUse();

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_COMMON_ALLOCATOR_TUNING_H_
