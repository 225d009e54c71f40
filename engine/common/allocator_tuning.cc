#include "engine/common/allocator_tuning.h"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace circumplex {

namespace {

// CIRCUMPLEX_DEFAULT_MALLOC=1, or malloc settings in GLIBC_TUNABLES: leave
// the allocator as it is.
bool AllocatorLeftAlone() {
  const char* opt_out = std::getenv("CIRCUMPLEX_DEFAULT_MALLOC");
  if (opt_out != nullptr && std::strcmp(opt_out, "1") == 0) return true;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables != nullptr && std::strstr(tunables, "glibc.malloc.") != nullptr;
}

}  // namespace

bool TuneAllocatorForEngine() {
#if defined(__GLIBC__)
  if (AllocatorLeftAlone()) return false;
  constexpr int kMmapThreshold = 1 << 20;    // blocks below this come from the heap
  constexpr int kTrimThreshold = 256 << 20;  // free heap top kept before trimming
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

bool LimitAllocatorArenas(int arenas) {
#if defined(__GLIBC__)
  if (arenas <= 0 || AllocatorLeftAlone()) return false;
  return mallopt(M_ARENA_MAX, arenas) == 1;
#else
  (void)arenas;
  return false;
#endif
}

void ReleaseFreeMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

int64_t HeapBytesInUse() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  const struct mallinfo2 info = mallinfo2();
  return static_cast<int64_t>(info.uordblks + info.hblkhd);
#else
  return -1;
#endif
}

}  // namespace circumplex
