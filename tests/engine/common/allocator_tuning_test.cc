#include "engine/common/allocator_tuning.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "tests/support/time_scale.h"

namespace circumplex {
namespace {

#if defined(__GLIBC__)
TEST(AllocatorTuning, AppliesByDefaultOnGlibc) {
  if (testing::kUnderSanitizer) {
    GTEST_SKIP() << "the sanitizer's allocator replaces glibc's malloc: mallopt has no effect";
  }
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

TEST(AllocatorTuning, ArenaLimitIsOptionalAndOptsOutLikeTheRest) {
  ::unsetenv("CIRCUMPLEX_DEFAULT_MALLOC");
  ::unsetenv("GLIBC_TUNABLES");
  EXPECT_FALSE(LimitAllocatorArenas(0));  // 0: glibc's default, nothing changed
  ::setenv("CIRCUMPLEX_DEFAULT_MALLOC", "1", 1);
  EXPECT_FALSE(LimitAllocatorArenas(4));
  ::unsetenv("CIRCUMPLEX_DEFAULT_MALLOC");
  if (!testing::kUnderSanitizer) {
    EXPECT_TRUE(LimitAllocatorArenas(64));
  }
  ReleaseFreeMemory();  // callable at any time
}
#endif

}  // namespace
}  // namespace circumplex
