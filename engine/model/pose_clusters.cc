#include "engine/model/pose_clusters.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace circumplex {
namespace {

// A pose flattened for the O(n^2) loops: height, then 4 quaternion
// coefficients per bone.
constexpr int kFlatSize = 1 + 4 * kNumPoseBones;
using FlatPose = std::array<double, kFlatSize>;

FlatPose Flatten(const PoseDescriptor& p) {
  FlatPose f;
  f[0] = p.height;
  for (int b = 0; b < kNumPoseBones; ++b) {
    for (int c = 0; c < 4; ++c) f[1 + 4 * b + c] = p.bones[b].coeffs()[c];
  }
  return f;
}

// ||log(q_u^-1 q_v)||^2 = (half angle)^2, and for unit quaternions the half
// angle of q_u^-1 q_v is the angle between u and v as 4-vectors, taking the
// nearer of v and -v (as QuaternionLog takes the shorter rotation). It is
// computed from the chord, 2 asin(|u - v| / 2), which unlike acos(u . v)
// stays accurate for nearly equal poses and is exactly 0 for equal ones;
// no quaternion product is needed.
double FlatDistance(const FlatPose& u, const FlatPose& v, const PoseDistanceWeights& w) {
  double d = w.height * std::fabs(u[0] - v[0]);
  for (int b = 0; b < kNumPoseBones; ++b) {
    const double* a = &u[1 + 4 * b];
    const double* c = &v[1 + 4 * b];
    double minus = 0.0, plus = 0.0;
    for (int i = 0; i < 4; ++i) {
      minus += (a[i] - c[i]) * (a[i] - c[i]);
      plus += (a[i] + c[i]) * (a[i] + c[i]);
    }
    const double chord = std::sqrt(std::min(minus, plus));
    const double half_angle = 2.0 * std::asin(std::min(1.0, 0.5 * chord));
    d += w.bones[b] * half_angle * half_angle;
  }
  return d;
}

Status CheckWeights(double height, const std::array<double, kNumPoseBones>& bones) {
  if (!std::isfinite(height) || height < 0.0) {
    return InvalidArgumentError("pose clusters: height weight must be finite and >= 0");
  }
  for (int b = 0; b < kNumPoseBones; ++b) {
    if (!std::isfinite(bones[b]) || bones[b] < 0.0) {
      return InvalidArgumentError(std::string("pose clusters: weight of bone ") +
                                  GetPoseBoneInfo(static_cast<PoseBone>(b)).name +
                                  " must be finite and >= 0");
    }
  }
  return Status::Ok();
}

// Upper triangle (i < j) of an n x n symmetric matrix, row-major. The hot
// loops walk "all j != i" through Pair(i, j) without swapping indices.
class CondensedMatrix {
 public:
  explicit CondensedMatrix(int n)
      : n_(n), values_(static_cast<size_t>(n) * (n > 0 ? n - 1 : 0) / 2) {}
  float& at(int i, int j) { return values_[Index(i, j)]; }
  float at(int i, int j) const { return values_[Index(i, j)]; }
  // Index of (i, j), i < j: RowBase(i) + j.
  size_t RowBase(int i) const {
    return static_cast<size_t>(i) * (2 * static_cast<size_t>(n_) - i - 1) / 2 - i - 1;
  }
  float* data() { return values_.data(); }

 private:
  size_t Index(int i, int j) const {
    if (i > j) std::swap(i, j);
    return RowBase(i) + j;
  }
  int n_;
  std::vector<float> values_;
};

struct Merge {
  int a;  // lower slot; the merged cluster lives there afterwards
  int b;
  float distance;
};

// Dendrogram by the nearest-neighbour chain: grow a chain of nearest
// neighbours until two clusters are each other's nearest, merge them (a
// valid merge of the greedy algorithm because both linkages are reducible:
// a merged cluster is never nearer to a third than its parts were), keep the
// rest of the chain. Cluster distances follow Lance-Williams updates; `d` is
// overwritten. Merges come out in discovery order, not by height.
std::vector<Merge> Agglomerate(int n, PoseLinkage linkage, CondensedMatrix* d) {
  std::vector<Merge> merges;
  merges.reserve(n > 0 ? n - 1 : 0);
  std::vector<int> size(n, 1);
  std::vector<char> active(n, 1);
  std::vector<int> chain;
  chain.reserve(n);
  int num_active = n;
  int first_active = 0;
  while (num_active > 1) {
    if (chain.empty()) {
      while (!active[first_active]) ++first_active;
      chain.push_back(first_active);
    }
    const int a = chain.back();
    const int prev = chain.size() >= 2 ? chain[chain.size() - 2] : -1;
    int best = -1;
    float best_d = 0.0f;
    float* values = d->data();
    for (int c = 0; c < n; ++c) {
      if (c == a || !active[c]) continue;
      const float dc = c < a ? values[d->RowBase(c) + a] : values[d->RowBase(a) + c];
      if (best < 0 || dc < best_d) {
        best = c;
        best_d = dc;
      }
    }
    // Prefer the previous chain element on a tie, else the chain could cycle.
    if (prev >= 0 && d->at(a, prev) == best_d) best = prev;
    if (best != prev) {
      chain.push_back(best);
      continue;
    }
    chain.pop_back();
    chain.pop_back();
    const int lo = std::min(a, best);
    const int hi = std::max(a, best);
    merges.push_back({lo, hi, best_d});
    const double n_lo = size[lo];
    const double n_hi = size[hi];
    const double d_merged = best_d;
    for (int k = 0; k < n; ++k) {
      if (!active[k] || k == lo || k == hi) continue;
      const double d_lo = d->at(k, lo);
      const double d_hi = d->at(k, hi);
      double updated;
      if (linkage == PoseLinkage::kAverage) {
        updated = (n_lo * d_lo + n_hi * d_hi) / (n_lo + n_hi);
      } else {
        const double n_k = size[k];
        updated =
            ((n_lo + n_k) * d_lo + (n_hi + n_k) * d_hi - n_k * d_merged) / (n_lo + n_hi + n_k);
      }
      d->at(k, lo) = static_cast<float>(updated);
    }
    size[lo] += size[hi];
    active[hi] = 0;
    --num_active;
  }
  return merges;
}

int FindRoot(std::vector<int>* parent, int i) {
  while ((*parent)[i] != i) {
    (*parent)[i] = (*parent)[(*parent)[i]];
    i = (*parent)[i];
  }
  return i;
}

}  // namespace

double PoseDistance(const PoseDescriptor& u, const PoseDescriptor& v,
                    const PoseDistanceWeights& weights) {
  return FlatDistance(Flatten(u), Flatten(v), weights);
}

Status PoseClusters::Validate() const {
  if (medoids.empty()) return InvalidArgumentError("pose clusters: no medoids");
  if (sizes.size() != medoids.size()) {
    return InvalidArgumentError("pose clusters: " + std::to_string(sizes.size()) + " sizes for " +
                                std::to_string(medoids.size()) + " medoids");
  }
  for (size_t c = 0; c < medoids.size(); ++c) {
    Status s = ValidatePoseDescriptor(medoids[c]);
    if (!s.ok()) return s.WithContext("pose clusters: medoid " + std::to_string(c));
    if (sizes[c] < 0) return InvalidArgumentError("pose clusters: negative cluster size");
  }
  return CheckWeights(height_weight, bone_weights);
}

Result<PoseClusters> ClusterPoses(Span<const PoseDescriptor> poses,
                                  const PoseClusterOptions& options, std::vector<int>* labels) {
  if (options.linkage != PoseLinkage::kWard && options.linkage != PoseLinkage::kAverage) {
    return InvalidArgumentError("pose clusters: unknown linkage");
  }
  if (options.num_clusters < 1) {
    return InvalidArgumentError("pose clusters: num_clusters must be >= 1");
  }
  if (options.max_poses < options.num_clusters) {
    return InvalidArgumentError("pose clusters: max_poses must be >= num_clusters");
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWeights(options.weights.height, options.weights.bones));
  for (size_t i = 0; i < poses.size(); ++i) {
    Status s = ValidatePoseDescriptor(poses[i]);
    if (!s.ok()) return s.WithContext("pose clusters: input " + std::to_string(i));
  }

  // Thin to at most max_poses evenly spaced poses.
  const size_t total = poses.size();
  std::vector<size_t> chosen;
  if (total > static_cast<size_t>(options.max_poses)) {
    chosen.resize(options.max_poses);
    for (int i = 0; i < options.max_poses; ++i) chosen[i] = i * total / options.max_poses;
  } else {
    chosen.resize(total);
    std::iota(chosen.begin(), chosen.end(), size_t{0});
  }
  const int n = static_cast<int>(chosen.size());
  const int k = options.num_clusters;
  if (n < k) {
    return InvalidArgumentError("pose clusters: " + std::to_string(n) + " poses for " +
                                std::to_string(k) + " clusters");
  }

  std::vector<FlatPose> flat(n);
  for (int i = 0; i < n; ++i) flat[i] = Flatten(poses[chosen[i]]);
  CondensedMatrix original(n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      original.at(i, j) = static_cast<float>(FlatDistance(flat[i], flat[j], options.weights));
    }
  }
  CondensedMatrix working = original;
  std::vector<Merge> merges = Agglomerate(n, options.linkage, &working);

  // Cut the dendrogram: apply the n - k lowest merges (stable in discovery
  // order for equal heights) to a union-find over the poses.
  std::vector<int> order(merges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&merges](int x, int y) { return merges[x].distance < merges[y].distance; });
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int m = 0; m < n - k; ++m) {
    const int ra = FindRoot(&parent, merges[order[m]].a);
    const int rb = FindRoot(&parent, merges[order[m]].b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }

  // Members per cluster in increasing index; clusters by decreasing size,
  // then by first member.
  std::vector<std::vector<int>> members;
  std::vector<int> cluster_of_root(n, -1);
  for (int i = 0; i < n; ++i) {
    const int r = FindRoot(&parent, i);
    if (cluster_of_root[r] < 0) {
      cluster_of_root[r] = static_cast<int>(members.size());
      members.emplace_back();
    }
    members[cluster_of_root[r]].push_back(i);
  }
  std::stable_sort(
      members.begin(), members.end(),
      [](const std::vector<int>& x, const std::vector<int>& y) { return x.size() > y.size(); });

  PoseClusters out;
  out.height_weight = options.weights.height;
  out.bone_weights = options.weights.bones;
  std::vector<int> label_of(n, -1);
  for (size_t c = 0; c < members.size(); ++c) {
    const std::vector<int>& m = members[c];
    int medoid = m[0];
    double best_sum = 0.0;
    for (size_t x = 0; x < m.size(); ++x) {
      double sum = 0.0;
      for (size_t y = 0; y < m.size(); ++y) {
        if (x != y) sum += original.at(m[x], m[y]);
      }
      if (x == 0 || sum < best_sum) {
        best_sum = sum;
        medoid = m[x];
      }
      label_of[m[x]] = static_cast<int>(c);
    }
    out.medoids.push_back(poses[chosen[medoid]]);
    out.sizes.push_back(static_cast<int>(m.size()));
  }

  if (labels != nullptr) {
    labels->assign(total, -1);
    for (int i = 0; i < n; ++i) (*labels)[chosen[i]] = label_of[i];
    for (size_t i = 0; i < total; ++i) {
      if ((*labels)[i] < 0) (*labels)[i] = AssignCluster(out, poses[i]);
    }
  }
  return out;
}

int AssignCluster(const PoseClusters& clusters, const PoseDescriptor& pose, double* distance) {
  const PoseDistanceWeights w = clusters.weights();
  const FlatPose p = Flatten(pose);
  int best = -1;
  double best_d = 0.0;
  for (int c = 0; c < clusters.num_clusters(); ++c) {
    const double d = FlatDistance(p, Flatten(clusters.medoids[c]), w);
    if (best < 0 || d < best_d) {
      best = c;
      best_d = d;
    }
  }
  if (distance != nullptr) *distance = best_d;
  return best;
}

}  // namespace circumplex
