#include "engine/synthesis/compact_deltas.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace circumplex {
namespace {

// Changes as the IK leaves them: most rotations and translations exact
// identities, with the values Expand must not mistake for them (-0, a
// rotation by 2 pi, a NaN payload).
std::vector<KeyframeDelta> MixedDeltas() {
  std::vector<KeyframeDelta> deltas(4);
  for (size_t k = 0; k < deltas.size(); ++k) {
    KeyframeDelta& d = deltas[k];
    d.time_s = 0.25 * k;
    d.rotation.assign(5, Eigen::Quaterniond::Identity());
    d.translation.assign(3, Eigen::Vector3d::Zero());
  }
  deltas[0].rotation[2] = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  deltas[0].translation[0] = Eigen::Vector3d(0.5, -1.0, 2.0);
  deltas[1].rotation[0] = Eigen::Quaterniond(-1.0, 0.0, 0.0, 0.0);  // q and -q
  deltas[1].rotation[4] = Eigen::Quaterniond(1.0, -0.0, 0.0, 0.0);
  deltas[2].translation[2] = Eigen::Vector3d(-0.0, 0.0, 0.0);
  deltas[3].translation[1] = Eigen::Vector3d(std::nan("7"), 0.0, 0.0);
  return deltas;
}

bool SameBits(const std::vector<KeyframeDelta>& a, const std::vector<KeyframeDelta>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (std::memcmp(&a[k].time_s, &b[k].time_s, sizeof(double)) != 0) return false;
    if (a[k].rotation.size() != b[k].rotation.size() ||
        a[k].translation.size() != b[k].translation.size()) {
      return false;
    }
    if (std::memcmp(a[k].rotation.data(), b[k].rotation.data(),
                    a[k].rotation.size() * sizeof(Eigen::Quaterniond)) != 0 ||
        std::memcmp(a[k].translation.data(), b[k].translation.data(),
                    a[k].translation.size() * sizeof(Eigen::Vector3d)) != 0) {
      return false;
    }
  }
  return true;
}

TEST(CompactKeyframeDeltasTest, ExpandGivesTheChangesBackBitForBit) {
  const std::vector<KeyframeDelta> deltas = MixedDeltas();
  const Result<CompactKeyframeDeltas> compact =
      CompactKeyframeDeltas::From(Span<const KeyframeDelta>(deltas));
  ASSERT_TRUE(compact.ok()) << compact.status().ToString();
  EXPECT_EQ(compact->size(), 4);
  EXPECT_TRUE(SameBits(compact->Expand(), deltas));
  // Nothing in them that a plain comparison would tell from an identity is
  // lost: the -0 translation stays -0.
  EXPECT_TRUE(std::signbit(compact->Expand()[2].translation[2].x()));
  // One keyframe at a time, into vectors already holding another's.
  KeyframeDelta one = deltas[0];
  compact->ExpandKeyframe(3, &one);
  EXPECT_TRUE(SameBits({one}, {deltas[3]}));
}

TEST(CompactKeyframeDeltasTest, IdentitiesOnlyAndNone) {
  std::vector<KeyframeDelta> identities(3);
  for (KeyframeDelta& d : identities) {
    d.rotation.assign(22, Eigen::Quaterniond::Identity());
    d.translation.assign(22, Eigen::Vector3d::Zero());
  }
  identities[1].time_s = 1.0;
  const Result<CompactKeyframeDeltas> compact =
      CompactKeyframeDeltas::From(Span<const KeyframeDelta>(identities));
  ASSERT_TRUE(compact.ok());
  EXPECT_TRUE(SameBits(compact->Expand(), identities));
  const CompactKeyframeDeltas none;
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(none.Expand().empty());
}

TEST(CompactKeyframeDeltasTest, RefusesAChangeOfAnotherSkeleton) {
  std::vector<KeyframeDelta> deltas = MixedDeltas();
  deltas[2].rotation.pop_back();
  const Result<CompactKeyframeDeltas> compact =
      CompactKeyframeDeltas::From(Span<const KeyframeDelta>(deltas));
  ASSERT_FALSE(compact.ok());
  EXPECT_NE(compact.status().message().find("keyframe 2 has 4 rotations"), std::string::npos)
      << compact.status().ToString();
}

}  // namespace
}  // namespace circumplex
