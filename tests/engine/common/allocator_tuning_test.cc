#include "engine/common/allocator_tuning.h"

#include <cstdlib>

#include <gtest/gtest.h>

namespace circumplex {
namespace {

#if defined(__GLIBC__)
TEST(AllocatorTuning, AppliesByDefaultOnGlibc) {
  ::unsetenv("CIRCUMPLEX_DEFAULT_MALLOC");
  ::unsetenv("GLIBC_TUNABLES");
  EXPECT_TRUE(TuneAllocatorForEngine());
}

TEST(AllocatorTuning, TheEnvironmentOptsOut) {
  ::setenv("CIRCUMPLEX_DEFAULT_MALLOC", "1", 1);
  EXPECT_FALSE(TuneAllocatorForEngine());
  ::unsetenv("CIRCUMPLEX_DEFAULT_MALLOC");
}

TEST(AllocatorTuning, ExplicitGlibcTunablesWin) {
  ::unsetenv("CIRCUMPLEX_DEFAULT_MALLOC");
  ::setenv("GLIBC_TUNABLES", "glibc.malloc.mmap_threshold=131072", 1);
  EXPECT_FALSE(TuneAllocatorForEngine());
  ::unsetenv("GLIBC_TUNABLES");
}
#endif

}  // namespace
}  // namespace circumplex
