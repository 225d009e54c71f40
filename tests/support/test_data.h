// Where tests find real clips, and helpers shared by many tests.
//
// Real data lives in ../shared/data (read-only, never copied into the repo).
// Tests read it via CIRCUMPLEX_DATA_DIR (default: ../shared/data beside the
// checkout) and skip, visibly, when it is absent.
#ifndef CIRCUMPLEX_TESTS_SUPPORT_TEST_DATA_H_
#define CIRCUMPLEX_TESTS_SUPPORT_TEST_DATA_H_

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace circumplex::testing {

// The shared data folder (may not exist).
std::string DataDir();
bool HaveData();
// The repository root (for samples/, models/) and the build tree.
std::string SourceDir();
std::string BinaryDir();
// The repository's sample clip, samples/131_01.bvh (CMU, 120 Hz).
std::string SampleClip();

// Sorted paths of every .bvh below DataDir()/sub.
std::vector<std::string> ListBvh(const std::string& sub);
std::string ReadFileOrDie(const std::string& path);

// Tolerances with names, so tests say what they mean.
constexpr double kAngleTolDeg = 1e-4;
constexpr double kLengthTol = 1e-9;

}  // namespace circumplex::testing

// Skips the current test with a message naming the missing folder.
#define CIRCUMPLEX_REQUIRE_DATA()                                              \
  do {                                                                         \
    if (!::circumplex::testing::HaveData())                                    \
      GTEST_SKIP() << "no shared data at " << ::circumplex::testing::DataDir() \
                   << " (set CIRCUMPLEX_DATA_DIR)";                            \
  } while (0)

// Quaternions equal up to sign (q and -q are the same rotation).
#define EXPECT_QUAT_NEAR(a, b, tol)                                         \
  EXPECT_NEAR(std::abs((a).normalized().dot((b).normalized())), 1.0, (tol)) \
      << "quaternions differ: " << (a).coeffs().transpose() << " vs " << (b).coeffs().transpose()

#endif  // CIRCUMPLEX_TESTS_SUPPORT_TEST_DATA_H_
