// Pose clusters (paper section 3.5, ALGORITHM.md section 4).
//
// A feature that signals sadness in a crouch may be wrong for a stance, so
// the trainer selects features and fits regressions per pose cluster. Poses
// (pose_descriptor.h) are compared with Lee et al. (2002)'s distance
//
//   d(u, v) = w_h |h_u - h_v| + sum_b w_b ||log(q_ub^-1 q_vb)||^2
//
// where log is QuaternionLog (half-angle rotation vector), so the bone term
// is (angle/2)^2 in radians^2, and h is in body heights. Following the
// paper ("higher weights to the root and arm joints": the lower body mostly
// balances and walks, emotion shows in the upper body), the default weights
// are: spine 2.0 (root-adjacent), neck 1.0, shoulder line 1.5, upper arms 1.5,
// forearms 1.0, thighs 1.0, shins 0.5, height 1.0 per body height. A 90
// degree swing of an upper arm costs 1.5 * (pi/4)^2 = 0.93; crouching from 0.5
// to 0.3 body heights costs 0.2 for the height alone, plus the thighs.
//
// Clustering is agglomerative (bottom-up hierarchical), with one of two
// linkages, both updated by the Lance-Williams formula:
// - kWard (default): merge the pair whose union grows the within-cluster
//   dissimilarity least, d(k, i+j) = ((n_i + n_k) d_ik + (n_j + n_k) d_jk
//   - n_k d_ij) / (n_i + n_j + n_k). Lee's bone term is a squared angle,
//   like Ward's squared Euclidean distance; the height term is not, so this
//   is "Ward-like". It is the default because on real clips average
//   linkage splits off single outlier poses as clusters of their own
//   (Bandai-Namco, 119 poses, k = 5: sizes 82/33/2/1/1), useless for
//   per-cluster models, while Ward gives balanced posture groups
//   (41/24/23/22/9 on the same poses).
// - kAverage (UPGMA): the mean member-to-member distance.
// Both are reducible, so the nearest-neighbour-chain algorithm gives the
// exact greedy dendrogram in O(n^2) time over an O(n^2) float distance
// matrix; the pose count is therefore capped (max_poses; 3000 poses take
// 2 x 18 MB and about 1 s). The dendrogram is cut at num_clusters. Each
// cluster is represented by its medoid (the member with the least summed
// distance to the other members), and a new pose belongs to the nearest
// medoid.
//
// Deterministic: ties are broken by the lower index everywhere, and
// clusters are numbered by decreasing size (ties: lower first member), so
// identical input gives identical output.
#ifndef CIRCUMPLEX_ENGINE_MODEL_POSE_CLUSTERS_H_
#define CIRCUMPLEX_ENGINE_MODEL_POSE_CLUSTERS_H_

#include <array>
#include <vector>

#include "engine/common/span.h"
#include "engine/common/status.h"
#include "engine/model/pose_descriptor.h"

namespace circumplex {

// Indexed by PoseBone.
constexpr std::array<double, kNumPoseBones> kDefaultBoneWeights = {
    2.0,  // spine
    1.0,  // neck
    1.5,  // shoulder line
    1.5,  // left upper arm
    1.0,  // left forearm
    1.5,  // right upper arm
    1.0,  // right forearm
    1.0,  // left thigh
    0.5,  // left shin
    1.0,  // right thigh
    0.5,  // right shin
};
constexpr double kDefaultHeightWeight = 1.0;  // per body height

struct PoseDistanceWeights {
  double height = kDefaultHeightWeight;
  std::array<double, kNumPoseBones> bones = kDefaultBoneWeights;
};

// Lee et al.'s distance above; symmetric, >= 0, 0 for equal poses.
double PoseDistance(const PoseDescriptor& u, const PoseDescriptor& v,
                    const PoseDistanceWeights& weights = {});

enum class PoseLinkage : int { kWard = 0, kAverage = 1 };

struct PoseClusterOptions {
  int num_clusters = 5;
  PoseLinkage linkage = PoseLinkage::kWard;
  // More poses than this are thinned to an even, deterministic subsample
  // (indices floor(i * n / max_poses), i < max_poses) before clustering.
  int max_poses = 3000;
  PoseDistanceWeights weights;
};

// The fitted model: everything public so the bundle can store it field by
// field.
struct PoseClusters {
  std::vector<PoseDescriptor> medoids;  // one per cluster, cluster order
  std::vector<int> sizes;               // training poses per cluster
  double height_weight = kDefaultHeightWeight;
  std::array<double, kNumPoseBones> bone_weights = kDefaultBoneWeights;

  int num_clusters() const { return static_cast<int>(medoids.size()); }
  PoseDistanceWeights weights() const { return {height_weight, bone_weights}; }
  // At least one medoid, sizes matching medoids, valid medoid poses, finite
  // non-negative weights.
  Status Validate() const;
};

// Clusters `poses` (the trainer passes a subsample, e.g. every 5th frame).
// Fails when num_clusters < 1, max_poses < num_clusters, fewer poses than
// clusters (after thinning), or a pose is invalid. If `labels` is given it
// receives the cluster of every input pose (of the thinned poses' nearest
// medoid for poses left out by thinning).
Result<PoseClusters> ClusterPoses(Span<const PoseDescriptor> poses,
                                  const PoseClusterOptions& options = {},
                                  std::vector<int>* labels = nullptr);

// Index of the nearest medoid (ties: lower index); `distance`, if given,
// receives the distance to it. `clusters` must be valid.
int AssignCluster(const PoseClusters& clusters, const PoseDescriptor& pose,
                  double* distance = nullptr);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_POSE_CLUSTERS_H_
