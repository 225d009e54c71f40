// Process-wide allocator settings for programs that run the engine.
//
// An analysis or a stylization allocates buffers in proportion to its clip
// (world positions, feature tracks, window rows, output frames) and frees
// them at the end of the call. With glibc's defaults the larger blocks are
// mmapped, or trimmed back to the kernel when freed, so every call pays
// first-touch page faults for all of them: on the virtualised 2-core
// machines here that was two thirds of the analysis time (7.9 ms against
// 2.6 ms CPU for a 680-frame clip). Blocks below 1 MiB (every buffer of a
// clip up to about 1,000 frames) therefore come from the heap, and freed
// heap memory is kept, so the next call reuses warm pages. Larger blocks
// are still mmapped and go back to the kernel when freed: kept in the heap,
// a long clip's freed buffers left holes that later, larger ones could not
// fill, and a 20,000-frame Stylize peaked 8 MiB (0.4x its decoded clip)
// higher (memory_bench, both of its edits). Their page faults cost little
// against the work on so many frames: BM_Stylize at 2,720 frames 4% slower
// (150 against 144.5 ms, Release, 2 cores), at 680 frames unchanged.
//
// Call once at the start of main() (the server, the CLIs, the benchmarks);
// the engine libraries themselves never change process settings.
#ifndef CIRCUMPLEX_ENGINE_COMMON_ALLOCATOR_TUNING_H_
#define CIRCUMPLEX_ENGINE_COMMON_ALLOCATOR_TUNING_H_

#include <cstdint>

namespace circumplex {

// Sets glibc's mmap and trim thresholds (1 MiB and 256 MiB) unless the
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
