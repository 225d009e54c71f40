// Tests engine/model/pose_clusters.cc: Lee et al.'s distance against
// QuaternionLog, separation of three constructed posture groups, agreement
// with naive greedy Ward and average linkage, determinism, thinning, speed
// at the 3000-pose cap, and real Bandai-Namco poses.
#include "engine/model/pose_clusters.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/motion/bvh.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"
#include "tests/engine/model/test_poses.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

using testing::Posture;

// A jittered constructed posture (joints moved up to 3 cm, random facing
// and position, which the descriptor removes).
PoseDescriptor Sample(Posture posture, std::mt19937* rng) {
  std::vector<Eigen::Vector3d> body = testing::BodyPositions(posture);
  testing::Jitter(&body, 0.03, rng);
  testing::Placement at;
  at.yaw_deg = std::uniform_real_distribution<double>(-180, 180)(*rng);
  at.offset_m = Eigen::Vector3d(std::uniform_real_distribution<double>(-5, 5)(*rng), 1.0, 0.0);
  auto d = ComputePoseDescriptor(testing::ToWorld(body, at), testing::TestMap(),
                                 testing::TestMetrics(at));
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? *d : PoseDescriptor();
}

PoseDescriptor RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> n;
  PoseDescriptor p;
  p.height = std::uniform_real_distribution<double>(0.2, 0.6)(*rng);
  for (Eigen::Quaterniond& q : p.bones) {
    q = Eigen::Quaterniond(n(*rng), n(*rng), n(*rng), n(*rng)).normalized();
  }
  return p;
}

bool SamePose(const PoseDescriptor& a, const PoseDescriptor& b) {
  if (a.height != b.height) return false;
  for (int i = 0; i < kNumPoseBones; ++i) {
    if (a.bones[i].coeffs() != b.bones[i].coeffs()) return false;
  }
  return true;
}

// Partition as a set of member sets, for order-free comparison.
std::set<std::set<int>> Partition(const std::vector<int>& labels) {
  std::map<int, std::set<int>> by_label;
  for (size_t i = 0; i < labels.size(); ++i) by_label[labels[i]].insert(static_cast<int>(i));
  std::set<std::set<int>> out;
  for (auto& [label, members] : by_label) out.insert(members);
  return out;
}

// O(n^3) textbook average linkage: merge the closest pair of clusters by
// mean member distance until k remain.
std::vector<int> NaiveAverageLinkage(const std::vector<PoseDescriptor>& poses, int k) {
  const int n = static_cast<int>(poses.size());
  std::vector<std::vector<double>> d(n, std::vector<double>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d[i][j] = PoseDistance(poses[i], poses[j]);
  }
  std::vector<std::vector<int>> clusters;
  for (int i = 0; i < n; ++i) clusters.push_back({i});
  while (static_cast<int>(clusters.size()) > k) {
    double best = 1e300;
    size_t ba = 0, bb = 0;
    for (size_t a = 0; a < clusters.size(); ++a) {
      for (size_t b = a + 1; b < clusters.size(); ++b) {
        double sum = 0.0;
        for (int x : clusters[a]) {
          for (int y : clusters[b]) sum += d[x][y];
        }
        const double mean = sum / (clusters[a].size() * clusters[b].size());
        if (mean < best) {
          best = mean;
          ba = a;
          bb = b;
        }
      }
    }
    clusters[ba].insert(clusters[ba].end(), clusters[bb].begin(), clusters[bb].end());
    clusters.erase(clusters.begin() + bb);
  }
  std::vector<int> labels(n);
  for (size_t c = 0; c < clusters.size(); ++c) {
    for (int x : clusters[c]) labels[x] = static_cast<int>(c);
  }
  return labels;
}

// O(n^3) greedy Ward: repeatedly merge the globally closest pair, with
// Lance-Williams updates in double precision.
std::vector<int> NaiveWard(const std::vector<PoseDescriptor>& poses, int k) {
  const int n = static_cast<int>(poses.size());
  std::vector<std::vector<double>> d(n, std::vector<double>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d[i][j] = PoseDistance(poses[i], poses[j]);
  }
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i) members[i] = {i};
  std::vector<bool> alive(n, true);
  for (int remaining = n; remaining > k; --remaining) {
    double best = 1e300;
    int a = -1, b = -1;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (alive[i] && alive[j] && d[i][j] < best) {
          best = d[i][j];
          a = i;
          b = j;
        }
      }
    }
    const double na = members[a].size(), nb = members[b].size();
    for (int x = 0; x < n; ++x) {
      if (!alive[x] || x == a || x == b) continue;
      const double nx = members[x].size();
      d[a][x] = d[x][a] =
          ((na + nx) * d[a][x] + (nb + nx) * d[b][x] - nx * d[a][b]) / (na + nb + nx);
    }
    members[a].insert(members[a].end(), members[b].begin(), members[b].end());
    alive[b] = false;
  }
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) {
    if (!alive[i]) continue;
    for (int x : members[i]) labels[x] = i;
  }
  return labels;
}

TEST(PoseClustersValidity, RefusesBadInput) {
  std::mt19937 rng(1);
  std::vector<PoseDescriptor> poses;
  for (int i = 0; i < 4; ++i) poses.push_back(RandomPose(&rng));
  PoseClusterOptions o;
  o.num_clusters = 0;
  EXPECT_FALSE(ClusterPoses(poses, o).ok());
  o.num_clusters = 5;
  EXPECT_FALSE(ClusterPoses(poses, o).ok()) << "4 poses, 5 clusters";
  o.num_clusters = 2;
  o.max_poses = 1;
  EXPECT_FALSE(ClusterPoses(poses, o).ok());
  o = {};
  o.num_clusters = 2;
  o.weights.bones[4] = -1.0;
  EXPECT_FALSE(ClusterPoses(poses, o).ok());
  o.weights.bones[4] = 1.0;
  o.linkage = static_cast<PoseLinkage>(7);
  EXPECT_FALSE(ClusterPoses(poses, o).ok()) << "unknown linkage";
  o.linkage = PoseLinkage::kWard;
  o.weights.bones[4] = 1.0;
  poses[2].bones[1] = Eigen::Quaterniond(0, 0, 0, 0);
  auto bad = ClusterPoses(poses, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("input 2"), std::string::npos) << bad.status().message();

  PoseClusters c;
  EXPECT_FALSE(c.Validate().ok()) << "no medoids";
  c.medoids.push_back(PoseDescriptor());
  EXPECT_FALSE(c.Validate().ok()) << "sizes missing";
  c.sizes.push_back(3);
  EXPECT_TRUE(c.Validate().ok());
  c.height_weight = std::nan("");
  EXPECT_FALSE(c.Validate().ok());
}

TEST(PoseDistance, MatchesLeeFormulaWithQuaternionLog) {
  std::mt19937 rng(2);
  PoseDistanceWeights w;
  w.height = 0.7;
  for (int b = 0; b < kNumPoseBones; ++b) w.bones[b] = 0.5 + 0.1 * b;
  for (int trial = 0; trial < 20; ++trial) {
    const PoseDescriptor u = RandomPose(&rng);
    const PoseDescriptor v = RandomPose(&rng);
    double expected = w.height * std::fabs(u.height - v.height);
    for (int b = 0; b < kNumPoseBones; ++b) {
      expected += w.bones[b] * QuaternionLog(u.bones[b].inverse() * v.bones[b]).squaredNorm();
    }
    EXPECT_NEAR(PoseDistance(u, v, w), expected, 1e-9);
    EXPECT_NEAR(PoseDistance(u, v, w), PoseDistance(v, u, w), 1e-12);
    EXPECT_EQ(PoseDistance(u, u, w), 0.0);
    // q and -q are the same rotation.
    PoseDescriptor flipped = v;
    for (Eigen::Quaterniond& q : flipped.bones) q.coeffs() *= -1.0;
    EXPECT_NEAR(PoseDistance(u, flipped, w), PoseDistance(u, v, w), 1e-9);
  }
  // Defaults: arms weigh more than shins.
  EXPECT_GT(kDefaultBoneWeights[static_cast<int>(PoseBone::kLeftUpperArm)],
            kDefaultBoneWeights[static_cast<int>(PoseBone::kLeftShin)]);
  EXPECT_GT(kDefaultBoneWeights[static_cast<int>(PoseBone::kSpine)],
            kDefaultBoneWeights[static_cast<int>(PoseBone::kLeftThigh)]);
}

TEST(PoseClusters, SeparatesStandingCrouchingAndArmsUp) {
  std::mt19937 rng(3);
  const Posture kinds[3] = {Posture::kStandArmsDown, Posture::kCrouch, Posture::kArmsUp};
  std::vector<PoseDescriptor> poses;
  std::vector<int> truth;
  for (int i = 0; i < 150; ++i) {
    // Uneven, interleaved groups: 60 / 50 / 40.
    const int kind = i % 5 < 2 ? 0 : (i % 5 < 4 && i < 125 ? 1 : 2);
    poses.push_back(Sample(kinds[kind], &rng));
    truth.push_back(kind);
  }
  PoseClusterOptions o;
  o.num_clusters = 3;
  o.linkage = PoseLinkage::kAverage;
  std::vector<int> labels;
  ASSERT_TRUE(ClusterPoses(poses, o, &labels).ok());
  EXPECT_EQ(Partition(labels), Partition(truth)) << "average linkage";
  o.linkage = PoseLinkage::kWard;
  auto clusters = ClusterPoses(poses, o, &labels);
  ASSERT_TRUE(clusters.ok()) << clusters.status().ToString();
  EXPECT_TRUE(clusters->Validate().ok());
  ASSERT_EQ(clusters->num_clusters(), 3);
  EXPECT_EQ(Partition(labels), Partition(truth)) << "every cluster is one posture";
  // Numbered by decreasing size.
  EXPECT_GE(clusters->sizes[0], clusters->sizes[1]);
  EXPECT_GE(clusters->sizes[1], clusters->sizes[2]);
  EXPECT_EQ(clusters->sizes[0] + clusters->sizes[1] + clusters->sizes[2], 150);

  // Medoid = member with the least summed distance (brute force).
  for (int c = 0; c < 3; ++c) {
    double best = 1e300;
    int best_i = -1;
    for (size_t i = 0; i < poses.size(); ++i) {
      if (labels[i] != c) continue;
      double sum = 0.0;
      for (size_t j = 0; j < poses.size(); ++j) {
        if (labels[j] == c) sum += PoseDistance(poses[i], poses[j]);
      }
      if (sum < best - 1e-6) {
        best = sum;
        best_i = static_cast<int>(i);
      }
    }
    ASSERT_GE(best_i, 0);
    EXPECT_TRUE(SamePose(clusters->medoids[c], poses[best_i])) << "cluster " << c;
  }

  // New samples go to their posture's cluster.
  std::map<int, int> cluster_of_kind;
  for (size_t i = 0; i < poses.size(); ++i) cluster_of_kind[truth[i]] = labels[i];
  for (int trial = 0; trial < 30; ++trial) {
    const int kind = trial % 3;
    double d = -1.0;
    EXPECT_EQ(AssignCluster(*clusters, Sample(kinds[kind], &rng), &d), cluster_of_kind[kind]);
    EXPECT_GE(d, 0.0);
  }
}

TEST(PoseClusters, DeterministicForIdenticalInput) {
  std::mt19937 rng(4);
  std::vector<PoseDescriptor> poses;
  for (int i = 0; i < 300; ++i) {
    poses.push_back(i % 2 ? RandomPose(&rng) : Sample(Posture::kStandArmsDown, &rng));
  }
  // Exact duplicates create distance ties; they must be broken the same way.
  for (int i = 0; i < 20; ++i) poses.push_back(poses[i * 7]);
  std::vector<int> labels_a, labels_b;
  auto a = ClusterPoses(poses, {}, &labels_a);
  auto b = ClusterPoses(poses, {}, &labels_b);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(labels_a, labels_b);
  EXPECT_EQ(a->sizes, b->sizes);
  ASSERT_EQ(a->num_clusters(), 5);
  for (int c = 0; c < 5; ++c) EXPECT_TRUE(SamePose(a->medoids[c], b->medoids[c]));
}

TEST(PoseClusters, AgreesWithNaiveGreedyClustering) {
  std::mt19937 rng(5);
  std::vector<PoseDescriptor> poses;
  const Posture kinds[3] = {Posture::kStandArmsDown, Posture::kCrouch, Posture::kArmsUp};
  for (int i = 0; i < 45; ++i) {
    poses.push_back(i % 4 == 3 ? RandomPose(&rng) : Sample(kinds[i % 3], &rng));
  }
  for (int k = 1; k <= 8; ++k) {
    PoseClusterOptions o;
    o.num_clusters = k;
    std::vector<int> labels;
    o.linkage = PoseLinkage::kAverage;
    ASSERT_TRUE(ClusterPoses(poses, o, &labels).ok());
    EXPECT_EQ(Partition(labels), Partition(NaiveAverageLinkage(poses, k))) << "average, k = " << k;
    o.linkage = PoseLinkage::kWard;
    ASSERT_TRUE(ClusterPoses(poses, o, &labels).ok());
    EXPECT_EQ(Partition(labels), Partition(NaiveWard(poses, k))) << "ward, k = " << k;
  }
}

TEST(PoseClusters, ThinsToMaxPosesAndLabelsEveryPose) {
  std::mt19937 rng(6);
  std::vector<PoseDescriptor> poses;
  for (int i = 0; i < 120; ++i) {
    poses.push_back(Sample(i % 2 ? Posture::kCrouch : Posture::kArmsUp, &rng));
  }
  PoseClusterOptions o;
  o.num_clusters = 2;
  o.max_poses = 50;
  std::vector<int> labels;
  auto c = ClusterPoses(poses, o, &labels);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->sizes[0] + c->sizes[1], 50);
  ASSERT_EQ(labels.size(), 120u);
  // Thinned-out poses still land with their posture.
  for (size_t i = 2; i < poses.size(); ++i) EXPECT_EQ(labels[i], labels[i % 2]) << i;
}

TEST(PoseClusters, ThreeThousandPosesClusterQuickly) {
  std::mt19937 rng(7);
  const Posture kinds[3] = {Posture::kStandArmsDown, Posture::kCrouch, Posture::kArmsUp};
  std::vector<PoseDescriptor> poses;
  for (int i = 0; i < 3000; ++i) {
    poses.push_back(i % 4 == 0 ? RandomPose(&rng) : Sample(kinds[i % 3], &rng));
  }
  const auto start = std::chrono::steady_clock::now();
  auto c = ClusterPoses(poses);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->num_clusters(), 5);
  std::cout << "clustered 3000 poses into 5 in " << seconds << " s\n";
  EXPECT_LT(seconds, 5.0);
}

TEST(PoseClustersRealData, BandaiPosesClusterDeterministically) {
  CIRCUMPLEX_REQUIRE_DATA();
  // Every 5th frame of one clip per motion group, as the trainer does.
  std::vector<PoseDescriptor> poses;
  std::vector<std::string> group_of_pose;
  for (const std::string name : {"bow", "run", "walk", "dash", "guide", "byebye"}) {
    const std::string path =
        testing::DataDir() + "/bandai-namco-1/bvh/dataset-1_" + name + "_normal_001.bvh";
    auto clip = LoadBvhClip(path);
    ASSERT_TRUE(clip.ok()) << path << ": " << clip.status().ToString();
    auto map = MapHumanoid(clip->skeleton());
    ASSERT_TRUE(map.ok());
    const std::vector<Eigen::Vector3d> world = WorldPositions(*clip);
    auto body = MeasureBody(*clip, *map, world);
    ASSERT_TRUE(body.ok());
    auto p = ComputePoseDescriptors(world, clip->num_joints(), *map, *body, 5);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    poses.insert(poses.end(), p->begin(), p->end());
    group_of_pose.insert(group_of_pose.end(), p->size(), name);
  }
  std::vector<int> labels_a, labels_b;
  auto a = ClusterPoses(poses, {}, &labels_a);
  auto b = ClusterPoses(poses, {}, &labels_b);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(labels_a, labels_b);
  EXPECT_TRUE(a->Validate().ok());
  // A medoid's own cluster is the cluster it represents.
  for (int c = 0; c < a->num_clusters(); ++c) EXPECT_EQ(AssignCluster(*a, a->medoids[c]), c);
  // The deepest bow frames (spine > 25 degrees) differ from upright walking
  // frames: they do not share the walk's main cluster.
  std::map<int, int> walk_count;
  std::vector<int> deep_bow;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (group_of_pose[i] == "walk") ++walk_count[labels_a[i]];
    if (group_of_pose[i] == "bow" && QuaternionAngleRad(poses[i].bones[0]) * 180 / M_PI > 25.0) {
      deep_bow.push_back(labels_a[i]);
    }
  }
  ASSERT_FALSE(deep_bow.empty());
  const int walk_main =
      std::max_element(walk_count.begin(), walk_count.end(), [](auto& x, auto& y) {
        return x.second < y.second;
      })->first;
  for (int label : deep_bow) EXPECT_NE(label, walk_main);
  std::cout << poses.size() << " real poses, cluster sizes:";
  for (int s : a->sizes) std::cout << " " << s;
  std::cout << "\n";
}

}  // namespace
}  // namespace circumplex
