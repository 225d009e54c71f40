// Humanoid mapping: name tokens narrow the candidates, the hierarchy decides.
//
// Names alone are ambiguous across conventions: "LeftShoulder" is the
// clavicle in Mixamo and Unity but the upper-arm ball joint in CMU, "L_Foot"
// is the toe end in SMPL while "foot_l" is the ankle in Unreal, and CMU has
// both "LeftWrist" and "lhand" on one chain. So only the end effectors
// (hands, feet, head) are found by name; the rest follows from the chain
// above them: the elbow is the nearest elbow-like ancestor of the hand, the
// shoulder the joint the elbow's bone starts from, the pelvis the common
// ancestor of both hips, the chest that of both shoulders. Twist and roll
// bones and zero-length connectors are skipped when walking up, because they
// share their position with a real joint.
#include "engine/motion/humanoid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>

#include "engine/common/ascii.h"
#include "engine/motion/forward_kinematics.h"

namespace circumplex {
namespace {

// ---------------------------------------------------------------------------
// Name tokens.

// Words a lower-case run may be glued from ("lowerarm", "lhand",
// "rightupleg", "toebase", "headtop"). Only used to split runs that are not
// themselves a word.
const char* const kVocabulary[] = {
    "left",  "right",  "upper",   "lower", "up",    "low",    "fore",     "mid",      "head",
    "top",   "end",    "neck",    "spine", "chest", "back",   "hip",      "hips",     "pelvis",
    "root",  "arm",    "leg",     "hand",  "wrist", "elbow",  "shoulder", "clavicle", "collar",
    "thigh", "knee",   "calf",    "shin",  "foot",  "ankle",  "toe",      "toes",     "ball",
    "base",  "finger", "fingers", "thumb", "index", "middle", "ring",     "pinky",    "twist",
    "roll",  "joint",  "site",    "tip",   "nub",   "heel",
};

bool InVocabulary(std::string_view w) {
  for (const char* v : kVocabulary) {
    if (w == v) return true;
  }
  return false;
}

// Splits `run` into vocabulary words, allowing a leading single-letter side
// ("l", "r") as in CMU's "lhand"; fewest pieces wins. Returns false when no
// complete split exists.
bool SplitCompound(const std::string& run, std::vector<std::string>* out) {
  const size_t n = run.size();
  // best[i]: fewest pieces covering run[0, i); prev[i]: where the last began.
  std::vector<int> best(n + 1, -1), prev(n + 1, -1);
  best[0] = 0;
  for (size_t i = 0; i < n; ++i) {
    if (best[i] < 0) continue;
    for (size_t k = i + 1; k <= n; ++k) {
      const std::string_view piece(run.data() + i, k - i);
      const bool side_letter = i == 0 && k == 1 && (piece == "l" || piece == "r");
      if (!side_letter && !InVocabulary(piece)) continue;
      if (best[k] < 0 || best[i] + 1 < best[k]) {
        best[k] = best[i] + 1;
        prev[k] = static_cast<int>(i);
      }
    }
  }
  if (best[n] < 0) return false;
  std::vector<std::string> pieces;
  for (int k = static_cast<int>(n); k > 0; k = prev[k]) {
    pieces.push_back(run.substr(prev[k], k - prev[k]));
  }
  out->insert(out->end(), pieces.rbegin(), pieces.rend());
  return true;
}

// Lower-case tokens of a joint name: the namespace ("mixamorig:", Maya's
// "a|b") is dropped, then the name splits on non-alphanumerics, camelCase
// and letter/digit boundaries ("LHipJoint" -> l hip joint), then glued runs
// split into vocabulary words.
std::vector<std::string> Tokenize(std::string_view name) {
  const size_t ns = name.find_last_of(":|");
  if (ns != std::string_view::npos) name.remove_prefix(ns + 1);
  std::vector<std::string> runs;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) runs.push_back(AsciiLower(cur));
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const unsigned char p = static_cast<unsigned char>(cur.back());
      const bool next_lower =
          i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      if ((std::islower(p) && std::isupper(c)) ||                // leftHand
          (std::isupper(p) && std::isupper(c) && next_lower) ||  // LHip
          (std::isdigit(p) != 0) != (std::isdigit(c) != 0)) {    // Spine1
        flush();
      }
    }
    cur.push_back(static_cast<char>(c));
  }
  flush();
  std::vector<std::string> tokens;
  for (const std::string& run : runs) {
    if (InVocabulary(run) || std::isdigit(static_cast<unsigned char>(run[0])) ||
        !SplitCompound(run, &tokens)) {
      tokens.push_back(run);
    }
  }
  return tokens;
}

enum class Side { kNone, kLeft, kRight };

// What a joint's name says, computed once per joint.
struct NameInfo {
  std::vector<std::string> tokens;
  Side side = Side::kNone;

  bool Has(std::string_view t) const {
    return std::find(tokens.begin(), tokens.end(), t) != tokens.end();
  }
  template <size_t N>
  bool HasAny(const char* const (&ts)[N]) const {
    for (const char* t : ts) {
      if (Has(t)) return true;
    }
    return false;
  }
  bool IsTwist() const { return Has("twist") || Has("roll"); }
  // Leaf markers: "HeadTop_End", "head_end", "HandTip_L", "Bip01 HeadNub".
  bool IsTerminal() const {
    static const char* const kTerminal[] = {"end", "site", "tip", "nub", "top"};
    return HasAny(kTerminal);
  }
  bool IsFinger() const {
    static const char* const kFinger[] = {"finger", "fingers", "thumb",     "index",
                                          "middle", "ring",    "pinky",     "little",
                                          "palm",   "carpal",  "metacarpal"};
    return HasAny(kFinger);
  }
  bool IsToe() const { return Has("toe") || Has("toes") || Has("ball"); }
  bool IsUpper() const { return Has("up") || Has("upper") || Has("thigh"); }
  bool IsLower() const { return Has("lower") || Has("low") || Has("fore"); }
  bool Plain() const { return !IsTwist() && !IsTerminal(); }

  bool HandLike() const { return (Has("hand") || Has("wrist")) && !IsFinger() && Plain(); }
  bool ElbowLike() const {
    return (Has("elbow") || (Has("arm") && IsLower())) && !IsFinger() && Plain();
  }
  bool FootLike() const {
    return (Has("foot") || Has("ankle")) && !IsToe() && !Has("heel") && Plain();
  }
  // Mixamo/Aalto "LeftLeg" is the shin; "LeftUpLeg"/"UpperLeg_L" the thigh.
  bool KneeLike() const {
    return (Has("knee") || Has("calf") || Has("shin") || (Has("leg") && !IsUpper())) && Plain();
  }
  bool ToeLike() const { return IsToe() && !IsTerminal(); }
  bool HeadLike() const { return Has("head") && side == Side::kNone && Plain(); }
  bool NeckLike() const { return Has("neck") && Plain(); }
};

NameInfo Describe(std::string_view name) {
  NameInfo info;
  info.tokens = Tokenize(name);
  const bool left = info.Has("left") || info.Has("l");
  const bool right = info.Has("right") || info.Has("r");
  if (left != right) info.side = left ? Side::kLeft : Side::kRight;
  return info;
}

// ---------------------------------------------------------------------------
// Hierarchy helpers.

class Mapper {
 public:
  explicit Mapper(const Skeleton& s) : s_(s) {
    info_.reserve(s.num_joints());
    double longest = 0.0;
    for (int j = 0; j < s.num_joints(); ++j) {
      info_.push_back(Describe(s.name(j)));
      longest = std::max(longest, s.bone_length(j));
    }
    zero_length_ = 1e-6 * longest;
  }

  const NameInfo& info(int j) const { return info_[j]; }

  int Depth(int j) const {
    int d = 0;
    for (int p = s_.parent(j); p >= 0; p = s_.parent(p)) ++d;
    return d;
  }
  // True when a is a strict ancestor of b.
  bool IsAncestor(int a, int b) const {
    for (int p = s_.parent(b); p >= 0; p = s_.parent(p)) {
      if (p == a) return true;
    }
    return false;
  }
  int CommonAncestor(int a, int b) const {
    for (int p = a; p >= 0; p = s_.parent(p)) {
      if (p == b || IsAncestor(p, b)) return p;
    }
    return -1;
  }
  // A twist/roll bone, or a joint sitting exactly on its parent, shares its
  // position with a real joint above it: walk past it.
  int SkipConnectorsUp(int j) const {
    while (j >= 0 && s_.parent(j) >= 0 &&
           (info_[j].IsTwist() || s_.bone_length(j) <= zero_length_)) {
      j = s_.parent(j);
    }
    return j;
  }

  // The end effector on `side` whose name matches `like`: the highest such
  // joint on its chain (CMU LeftWrist, not lhand below it; SMPL L_Ankle, not
  // L_Foot below it), preferring one with a limb-like ancestor (so a stray
  // IK helper at the root loses), then the shallowest, then file order.
  template <typename Like, typename LimbLike>
  int FindEffector(Side side, Like like, LimbLike limb_like) const {
    int best = -1;
    int best_limb = 0, best_depth = 0;
    for (int j = 0; j < s_.num_joints(); ++j) {
      if (info_[j].side != side || !like(info_[j])) continue;
      bool top = true, limb = false;
      for (int p = s_.parent(j); p >= 0; p = s_.parent(p)) {
        if (info_[p].side == side && like(info_[p])) top = false;
        if (OnSide(info_[p], side) && limb_like(info_[p])) limb = true;
      }
      if (!top) continue;
      const int depth = Depth(j);
      if (best < 0 || limb > best_limb || (limb == best_limb && depth < best_depth)) {
        best = j;
        best_limb = limb;
        best_depth = depth;
      }
    }
    return best;
  }

  // Nearest ancestor of j (excluding j) matching `like` and on `side`,
  // stopping before `stop` (-1: the root); else -1.
  template <typename Like>
  int NearestAncestor(int j, Side side, Like like, int stop = -1) const {
    for (int p = s_.parent(j); p >= 0 && p != stop; p = s_.parent(p)) {
      if (OnSide(info_[p], side) && like(info_[p])) return p;
    }
    return -1;
  }

  // The toe: the shallowest descendant of the foot with a toe-like name, else
  // the foot's only child (SMPL's L_Foot below L_Ankle), else none.
  int FindToe(int foot) const {
    int best = -1, best_depth = 0, children = 0, only_child = -1;
    for (int j = foot + 1; j < s_.num_joints(); ++j) {
      if (s_.parent(j) == foot) {
        ++children;
        only_child = j;
      }
      if (!IsAncestor(foot, j) || !info_[j].ToeLike()) continue;
      const int depth = Depth(j);
      if (best < 0 || depth < best_depth) {
        best = j;
        best_depth = depth;
      }
    }
    if (best >= 0) return best;
    return children == 1 ? only_child : -1;
  }

  // A joint belongs to a limb of `side` unless its name says another side.
  static bool OnSide(const NameInfo& info, Side side) {
    return info.side == side || info.side == Side::kNone;
  }

 private:
  const Skeleton& s_;
  std::vector<NameInfo> info_;
  double zero_length_ = 0.0;
};

int PartIndex(BodyPart p) { return static_cast<int>(p); }

// Missing parts, grouped by reason so the message stays short.
class MissingParts {
 public:
  void Add(BodyPart part, const std::string& reason) {
    for (auto& group : groups_) {
      if (group.first == reason) {
        group.second.push_back(part);
        return;
      }
    }
    groups_.push_back({reason, {part}});
  }
  bool empty() const { return groups_.empty(); }
  std::string Message() const {
    std::string m = "cannot find ";
    for (size_t g = 0; g < groups_.size(); ++g) {
      if (g > 0) m += "; ";
      for (size_t i = 0; i < groups_[g].second.size(); ++i) {
        if (i > 0) m += ", ";
        m += BodyPartName(groups_[g].second[i]);
      }
      m += " (" + groups_[g].first + ")";
    }
    m += "; add an override '" + std::string(BodyPartName(groups_[0].second[0])) + " = <joint>'";
    return m;
  }
  // NOT_FOUND naming each missing part as a subject (the server's
  // PreconditionFailure), with why it is missing and how to fix it.
  Status ToStatus() const {
    std::vector<Status::Subject> subjects;
    for (const auto& [why, parts] : groups_) {
      for (const BodyPart part : parts) {
        subjects.push_back({BodyPartName(part), why + "; add a humanoid override '" +
                                                    std::string(BodyPartName(part)) +
                                                    " = <joint>'"});
      }
    }
    return NotFoundError(Message())
        .WithReason(ErrorReason::kMissingBodyPart)
        .WithSubjects(std::move(subjects));
  }

 private:
  std::vector<std::pair<std::string, std::vector<BodyPart>>> groups_;
};

struct LimbParts {
  BodyPart end, middle, root;  // hand/elbow/shoulder or foot/knee/hip
};

}  // namespace

namespace {

// The map under construction. An overridden part is fixed: the automatic
// match may read it (get) but never replace it (set).
struct MapDraft {
  HumanoidMap map;
  std::array<bool, kNumBodyParts> overridden{};

  MapDraft() { map.joint.fill(-1); }
  int get(BodyPart p) const { return map.joint[PartIndex(p)]; }
  void set(BodyPart p, int j) {
    if (!overridden[PartIndex(p)]) map.joint[PartIndex(p)] = j;
  }
};

// The joint an override names: the exact name, else the one joint whose name
// matches ignoring case. -1 when none matches, -2 when several do ignoring
// case (an override must not silently pick one of them).
int FindOverrideJoint(const Skeleton& skeleton, const std::string& joint_name) {
  int j = skeleton.FindJoint(joint_name);
  if (j < 0) {  // forgive case, if that is unambiguous
    const std::string want = AsciiLower(joint_name);
    for (int k = 0; k < skeleton.num_joints(); ++k) {
      if (AsciiLower(skeleton.name(k)) != want) continue;
      if (j >= 0) {
        j = -2;
        break;
      }
      j = k;
    }
  }
  return j;
}

// Fixes every overridden part in `draft` before any automatic matching, so
// the match builds on them. Errors for a joint name that matches nothing or,
// ignoring case, more than one joint.
Status ApplyOverrides(const Skeleton& skeleton, const HumanoidOverrides& overrides,
                      MapDraft* draft) {
  for (const auto& [part, joint_name] : overrides.entries) {
    const int j = FindOverrideJoint(skeleton, joint_name);
    if (j == -2) {
      return InvalidArgumentError("override " + std::string(BodyPartName(part)) + " = " +
                                  joint_name + ": several joints match when case is ignored");
    }
    if (j < 0) {
      return NotFoundError("override " + std::string(BodyPartName(part)) + " = " + joint_name +
                           ": the skeleton has no joint named '" + joint_name + "'");
    }
    draft->map.joint[PartIndex(part)] = j;
    draft->overridden[PartIndex(part)] = true;
  }
  return Status::Ok();
}

// The end effector of a limb found by name: the hand (arm) or the foot (leg)
// on `side`, preferring one below an elbow-like (knee-like) joint.
int FindLimbEnd(const Mapper& m, Side side, bool arm) {
  return arm ? m.FindEffector(
                   side, [](const NameInfo& i) { return i.HandLike(); },
                   [](const NameInfo& i) { return i.ElbowLike() || i.Has("arm"); })
             : m.FindEffector(
                   side, [](const NameInfo& i) { return i.FootLike(); },
                   [](const NameInfo& i) { return i.KneeLike() || i.Has("leg"); });
}

// One limb: the effector (hand/foot) by name, then up the chain to the
// middle joint (elbow/knee) and the root (shoulder/hip). Parts that cannot be
// found go to `missing`, with the parts derived from them.
void MapLimb(const Skeleton& skeleton, const Mapper& m, Side side, const LimbParts& parts, bool arm,
             MapDraft* draft, MissingParts* missing) {
  const char* const side_word = side == Side::kLeft ? "left" : "right";
  if (draft->get(parts.end) < 0) draft->set(parts.end, FindLimbEnd(m, side, arm));
  const int end = draft->get(parts.end);
  if (end < 0) {
    missing->Add(parts.end, arm ? "no joint named like hand/wrist on that side"
                                : "no joint named like foot/ankle on that side");
    for (BodyPart p : {parts.middle, parts.root}) {
      if (draft->get(p) < 0) {
        missing->Add(p, std::string("derived from the missing ") + (arm ? "hand" : "foot"));
      }
    }
    return;
  }
  // The elbow (knee): the nearest elbow-like (knee-like) ancestor of the
  // effector, else the real joint the effector's bone starts from.
  if (draft->get(parts.middle) < 0) {
    int mid = arm ? m.NearestAncestor(end, side, [](const NameInfo& i) { return i.ElbowLike(); })
                  : m.NearestAncestor(end, side, [](const NameInfo& i) { return i.KneeLike(); });
    if (mid < 0) mid = m.SkipConnectorsUp(skeleton.parent(end));
    draft->set(parts.middle, mid);
  }
  const int mid = draft->get(parts.middle);
  if (mid < 0) {
    missing->Add(parts.middle, std::string("the ") + side_word + (arm ? " hand" : " foot") +
                                   " has no parent joint");
    if (draft->get(parts.root) < 0) {
      missing->Add(parts.root, std::string("derived from the missing ") + (arm ? "elbow" : "knee"));
    }
    return;
  }
  // The bone into the elbow (knee) starts at the shoulder (hip): never the
  // clavicle when an upper-arm joint sits in between.
  if (draft->get(parts.root) < 0 && skeleton.parent(mid) >= 0) {
    draft->set(parts.root, m.SkipConnectorsUp(skeleton.parent(mid)));
  }
  if (draft->get(parts.root) < 0) {
    missing->Add(parts.root, std::string("the ") + side_word + (arm ? " elbow" : " knee") +
                                 " has no parent joint");
  }
}

// All four limbs, then the toes below the feet found (optional: no error).
void MapLimbs(const Skeleton& skeleton, const Mapper& m, MapDraft* draft, MissingParts* missing) {
  MapLimb(skeleton, m, Side::kLeft,
          {BodyPart::kLeftHand, BodyPart::kLeftElbow, BodyPart::kLeftShoulder}, true, draft,
          missing);
  MapLimb(skeleton, m, Side::kRight,
          {BodyPart::kRightHand, BodyPart::kRightElbow, BodyPart::kRightShoulder}, true, draft,
          missing);
  MapLimb(skeleton, m, Side::kLeft, {BodyPart::kLeftFoot, BodyPart::kLeftKnee, BodyPart::kLeftHip},
          false, draft, missing);
  MapLimb(skeleton, m, Side::kRight,
          {BodyPart::kRightFoot, BodyPart::kRightKnee, BodyPart::kRightHip}, false, draft, missing);
  for (auto [foot, toe] : {std::pair{BodyPart::kLeftFoot, BodyPart::kLeftToe},
                           std::pair{BodyPart::kRightFoot, BodyPart::kRightToe}}) {
    if (draft->get(foot) >= 0 && draft->get(toe) < 0) draft->set(toe, m.FindToe(draft->get(foot)));
  }
}

// `part` as the common ancestor of the already mapped parts a and b (the
// pelvis of the hips, the chest of the shoulders); `why` when it cannot be.
void MapCommonAncestor(const Mapper& m, BodyPart part, BodyPart a, BodyPart b, const char* why,
                       MapDraft* draft, MissingParts* missing) {
  if (draft->get(part) >= 0) return;
  if (draft->get(a) >= 0 && draft->get(b) >= 0) {
    draft->set(part, m.CommonAncestor(draft->get(a), draft->get(b)));
  }
  if (draft->get(part) < 0) missing->Add(part, why);
}

// Trunk: pelvis and chest as common ancestors of the limb roots.
void MapTrunk(const Skeleton& skeleton, const Mapper& m, MapDraft* draft, MissingParts* missing) {
  MapCommonAncestor(m, BodyPart::kPelvis, BodyPart::kLeftHip, BodyPart::kRightHip,
                    "needs both hips", draft, missing);
  MapCommonAncestor(m, BodyPart::kChest, BodyPart::kLeftShoulder, BodyPart::kRightShoulder,
                    "needs both shoulders", draft, missing);
  // 3ds Max Biped hangs the clavicles from "Bip01 Neck": the chest is then
  // the spine joint below that neck.
  if (!draft->overridden[PartIndex(BodyPart::kChest)] && draft->get(BodyPart::kChest) > 0 &&
      m.info(draft->get(BodyPart::kChest)).NeckLike()) {
    draft->set(BodyPart::kChest, m.SkipConnectorsUp(skeleton.parent(draft->get(BodyPart::kChest))));
  }
}

// The head: the highest head-named joint, preferring one below the chest
// (-1: no chest); -1 when no joint is named like a head.
int FindHead(const Skeleton& skeleton, const Mapper& m, int chest) {
  int best = -1, best_below = 0, best_depth = 0;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (!m.info(j).HeadLike()) continue;
    const int below = chest >= 0 && m.IsAncestor(chest, j);
    const int depth = m.Depth(j);
    if (best < 0 || below > best_below || (below == best_below && depth < best_depth)) {
      best = j;
      best_below = below;
      best_depth = depth;
    }
  }
  return best;
}

// Head by name, then the neck between it and the chest.
void MapHeadAndNeck(const Skeleton& skeleton, const Mapper& m, MapDraft* draft,
                    MissingParts* missing) {
  const int chest = draft->get(BodyPart::kChest);
  if (draft->get(BodyPart::kHead) < 0) draft->set(BodyPart::kHead, FindHead(skeleton, m, chest));
  const int head = draft->get(BodyPart::kHead);
  if (head < 0) {
    missing->Add(BodyPart::kHead, "no joint named like head");
    if (draft->get(BodyPart::kNeck) < 0) {
      missing->Add(BodyPart::kNeck, "derived from the missing head");
    }
  } else if (draft->get(BodyPart::kNeck) < 0) {
    // The nearest neck-named joint between chest and head (CMU Neck, not
    // lowerneck), else the head's parent.
    int neck = m.NearestAncestor(
        head, Side::kNone, [](const NameInfo& i) { return i.NeckLike(); }, chest);
    if (neck < 0) neck = skeleton.parent(head);
    if (neck < 0 || neck == chest) {
      missing->Add(BodyPart::kNeck, "no joint between the chest and the head");
    } else {
      draft->set(BodyPart::kNeck, neck);
    }
  }
}

// Sanity, for overrides as much as for the automatic match: no joint plays
// two parts...
Status CheckDistinctJoints(const Skeleton& skeleton, const HumanoidMap& map) {
  for (int a = 0; a < kNumBodyParts; ++a) {
    for (int b = a + 1; b < kNumBodyParts; ++b) {
      if (map.joint[a] >= 0 && map.joint[a] == map.joint[b]) {
        return InvalidArgumentError(std::string(BodyPartName(static_cast<BodyPart>(a))) + " and " +
                                    BodyPartName(static_cast<BodyPart>(b)) +
                                    " are both mapped to joint '" + skeleton.name(map.joint[a]) +
                                    "'");
      }
    }
  }
  return Status::Ok();
}

// ...and every part hangs below the part above it on its chain.
Status CheckChains(const Skeleton& skeleton, const Mapper& m, const HumanoidMap& map) {
  const std::pair<BodyPart, BodyPart> chains[] = {
      {BodyPart::kLeftShoulder, BodyPart::kLeftElbow},
      {BodyPart::kLeftElbow, BodyPart::kLeftHand},
      {BodyPart::kRightShoulder, BodyPart::kRightElbow},
      {BodyPart::kRightElbow, BodyPart::kRightHand},
      {BodyPart::kLeftHip, BodyPart::kLeftKnee},
      {BodyPart::kLeftKnee, BodyPart::kLeftFoot},
      {BodyPart::kLeftFoot, BodyPart::kLeftToe},
      {BodyPart::kRightHip, BodyPart::kRightKnee},
      {BodyPart::kRightKnee, BodyPart::kRightFoot},
      {BodyPart::kRightFoot, BodyPart::kRightToe},
      {BodyPart::kPelvis, BodyPart::kLeftHip},
      {BodyPart::kPelvis, BodyPart::kRightHip},
      {BodyPart::kChest, BodyPart::kLeftShoulder},
      {BodyPart::kChest, BodyPart::kRightShoulder},
      {BodyPart::kNeck, BodyPart::kHead},
  };
  for (const auto& [upper, lower] : chains) {
    if (map[upper] < 0 || map[lower] < 0) continue;  // a missing toe
    if (!m.IsAncestor(map[upper], map[lower])) {
      return InvalidArgumentError(std::string(BodyPartName(lower)) + " ('" +
                                  skeleton.name(map[lower]) + "') is not below " +
                                  BodyPartName(upper) + " ('" + skeleton.name(map[upper]) +
                                  "') in the hierarchy");
    }
  }
  return Status::Ok();
}

}  // namespace

// Overrides first, then limbs (they anchor everything), trunk (from the limb
// roots), head and neck (below the chest); then the whole map is checked.
Result<HumanoidMap> MapHumanoid(const Skeleton& skeleton) {
  MapDraft draft;
  CIRCUMPLEX_RETURN_IF_ERROR(ApplyOverrides(skeleton, skeleton.humanoid_overrides(), &draft));

  const Mapper m(skeleton);
  MissingParts missing;
  MapLimbs(skeleton, m, &draft, &missing);
  MapTrunk(skeleton, m, &draft, &missing);
  MapHeadAndNeck(skeleton, m, &draft, &missing);
  if (!missing.empty()) return missing.ToStatus();

  CIRCUMPLEX_RETURN_IF_ERROR(CheckDistinctJoints(skeleton, draft.map));
  CIRCUMPLEX_RETURN_IF_ERROR(CheckChains(skeleton, m, draft.map));
  return draft.map;
}

// ---------------------------------------------------------------------------
// Body metrics.

namespace {

// Anthropometric allowances, as fractions of standing height H, from Winter,
// "Biomechanics and Motor Control of Human Movement" (4th ed., Fig. 4.1):
// the ankle (lateral malleolus) is 0.039 H above the sole; the top of the
// head is 1.000 H against 0.870 H at the chin, the level of the skull base
// where mocap rigs place their head joint, so 0.130 H lies above it.
constexpr double kAnkleHeightFraction = 0.039;
constexpr double kHeadTopFraction = 0.130;

// Median over up to this many evenly spaced frames: bone lengths are
// constant in practice, the median only guards against a few odd frames.
constexpr int kMaxLengthSamples = 256;

// Share of frames whose feet may be below the detected floor (noise, a
// foot slipping through): the floor is this percentile of the lowest foot.
constexpr double kFloorPercentile = 0.02;

struct UnitCandidate {
  const char* name;
  double metres;
};
constexpr UnitCandidate kUnits[] = {
    {"m", 1.0},       {"cm", 0.01},      {"mm", 0.001},
    {"inch", 0.0254}, {"cmu", 0.056444},  // CMU's unit: 1/0.45 inch
};
constexpr double kTypicalHeightM = 1.7;

// The map (and the positions, when given: `num_positions` of them) must fit
// the clip before anything is read.
Status CheckMeasureInputs(const Clip& clip, const HumanoidMap& map,
                          std::optional<size_t> num_positions) {
  const int frames = clip.num_frames();
  const int joints = clip.num_joints();
  if (frames <= 0) return InvalidArgumentError("cannot measure a body in a clip with no frames");
  if (num_positions && *num_positions != static_cast<size_t>(frames) * joints) {
    return InvalidArgumentError("expected " + std::to_string(static_cast<size_t>(frames) * joints) +
                                " world positions (frames x joints), got " +
                                std::to_string(*num_positions));
  }
  for (int i = 0; i < kNumBodyParts; ++i) {
    const int j = map.joint[i];
    const bool optional = IsOptionalBodyPart(static_cast<BodyPart>(i));
    if (j >= joints || j < -1 || (j == -1 && !optional)) {
      return InvalidArgumentError(std::string("humanoid map: ") +
                                  BodyPartName(static_cast<BodyPart>(i)) + " has joint index " +
                                  std::to_string(j) + " for a skeleton of " +
                                  std::to_string(joints) + " joints");
    }
  }
  return Status::Ok();
}

// The candidate up directions, axis-major: index 2 * axis + (sign < 0).
constexpr int kNumUpCandidates = 6;
double CandidateSign(int candidate) { return candidate % 2 == 0 ? 1.0 : -1.0; }
int CandidateOf(int up_axis, double up_sign) { return 2 * up_axis + (up_sign < 0.0 ? 1 : 0); }

// What MeasureBody reads from a clip's frames, gathered one frame at a time
// in clip order, so a caller never needs the whole clip's world positions:
// the summed pelvis-to-head vector, every joint's position at the frames the
// bone lengths are sampled at, and, because the up axis is known only once
// every frame is in, the summed hip drop and each frame's lowest foot along
// every candidate up direction (six doubles a frame). Each is the same
// expression, summed in the same frame order, as a read of the whole clip's
// positions would take, so the body is the same to the bit either way.
class BodyFrames {
 public:
  BodyFrames(const Clip& clip, const HumanoidMap& map)
      : map_(map), frames_(clip.num_frames()), joints_(clip.num_joints()) {
    const int samples = std::min(frames_, kMaxLengthSamples);
    for (int k = 0; k < samples; ++k) {
      sample_frames_.push_back(static_cast<int>(static_cast<int64_t>(k) * frames_ / samples));
    }
    sampled_.resize(sample_frames_.size() * static_cast<size_t>(joints_));
    for (std::vector<double>& lowest : lowest_foot_) lowest.resize(frames_);
  }

  // Frame `frame`'s world positions (num_joints), frames taken 0, 1, 2, ...
  void Add(int frame, const Eigen::Vector3d* world) {
    torso_sum_ += world[map_[BodyPart::kHead]] - world[map_[BodyPart::kPelvis]];
    const Eigen::Vector3d mid_hips =
        0.5 * (world[map_[BodyPart::kLeftHip]] + world[map_[BodyPart::kRightHip]]);
    const BodyPart feet[] = {BodyPart::kLeftFoot, BodyPart::kLeftToe, BodyPart::kRightFoot,
                             BodyPart::kRightToe};
    for (int c = 0; c < kNumUpCandidates; ++c) {
      const int axis = c / 2;
      const double sign = CandidateSign(c);
      hip_drop_sum_[c] += sign * (world[map_[BodyPart::kPelvis]] - mid_hips)[axis];
      double low = std::numeric_limits<double>::infinity();
      for (BodyPart p : feet) {
        if (map_[p] >= 0) low = std::min(low, sign * world[map_[p]][axis]);
      }
      lowest_foot_[c][frame] = low;
    }
    if (next_sample_ < sample_frames_.size() && sample_frames_[next_sample_] == frame) {
      std::copy(world, world + joints_, sampled_.begin() + next_sample_ * joints_);
      ++next_sample_;
    }
  }

  int frames() const { return frames_; }
  int joints() const { return joints_; }
  const Eigen::Vector3d& torso_sum() const { return torso_sum_; }
  double hip_drop_sum(const BodyMetrics& up) const {
    return hip_drop_sum_[CandidateOf(up.up_axis, up.up_sign)];
  }
  // Each frame's lowest foot or toe height along the up direction; taken.
  std::vector<double> TakeLowestFoot(const BodyMetrics& up) {
    std::vector<double> out = std::move(lowest_foot_[CandidateOf(up.up_axis, up.up_sign)]);
    for (std::vector<double>& lowest : lowest_foot_) lowest = std::vector<double>();
    return out;
  }
  size_t num_samples() const { return sample_frames_.size(); }
  // Joint `joint`'s position at the k-th sampled frame.
  const Eigen::Vector3d& sampled(size_t k, int joint) const {
    return sampled_[k * joints_ + joint];
  }

 private:
  const HumanoidMap& map_;
  int frames_;
  int joints_;
  Eigen::Vector3d torso_sum_ = Eigen::Vector3d::Zero();
  std::array<double, kNumUpCandidates> hip_drop_sum_{};
  std::array<std::vector<double>, kNumUpCandidates> lowest_foot_;
  std::vector<int> sample_frames_;  // kMaxLengthSamples at most, evenly spaced
  size_t next_sample_ = 0;
  std::vector<Eigen::Vector3d> sampled_;  // [sample * joints + joint]
};

// Distances between joints as medians over up to kMaxLengthSamples evenly
// spaced frames.
class BoneMeter {
 public:
  BoneMeter(const BodyFrames& frames, const Skeleton& skeleton)
      : frames_(frames), skeleton_(skeleton), scratch_(frames.num_samples()) {}

  // Median distance between joints a and b.
  double Distance(int a, int b) {
    for (size_t k = 0; k < scratch_.size(); ++k) {
      scratch_[k] = (frames_.sampled(k, a) - frames_.sampled(k, b)).norm();
    }
    std::nth_element(scratch_.begin(), scratch_.begin() + scratch_.size() / 2, scratch_.end());
    return scratch_[scratch_.size() / 2];
  }

  // Along the bones from `from` up to its ancestor `to` (or via their common
  // ancestor): the spine's length whatever its curvature in this clip.
  double ChainLength(int from, int to) {
    double len = 0.0;
    std::vector<bool> on_path(frames_.joints(), false);
    for (int p = to; p >= 0; p = skeleton_.parent(p)) on_path[p] = true;
    int j = from;
    for (; j >= 0 && !on_path[j]; j = skeleton_.parent(j)) {
      if (skeleton_.parent(j) >= 0) len += Distance(j, skeleton_.parent(j));
    }
    for (int k = to; k >= 0 && k != j; k = skeleton_.parent(k)) {
      if (skeleton_.parent(k) >= 0) len += Distance(k, skeleton_.parent(k));
    }
    return len;
  }

 private:
  const BodyFrames& frames_;
  const Skeleton& skeleton_;
  std::vector<double> scratch_;  // one value per sampled frame
};

// Up axis and sign from the mean pelvis-to-head vector over frames.
Status FindUpAxis(const BodyFrames& frames, BodyMetrics* out) {
  Eigen::Vector3d torso = frames.torso_sum();
  torso /= frames.frames();
  if (!torso.allFinite() || torso.norm() <= 0.0) {
    return InvalidArgumentError("head and pelvis coincide on average, so no up axis");
  }
  torso.cwiseAbs().maxCoeff(&out->up_axis);
  out->up_sign = torso[out->up_axis] >= 0.0 ? 1.0 : -1.0;
  return Status::Ok();
}

// Hip-knee-ankle length of each leg (0 left, 1 right); an error for a leg
// of zero length, or one negligible next to the spine.
Status MeasureLegs(BoneMeter* meter, const HumanoidMap& map, double spine, double legs[2]) {
  const BodyPart leg_parts[2][3] = {
      {BodyPart::kLeftHip, BodyPart::kLeftKnee, BodyPart::kLeftFoot},
      {BodyPart::kRightHip, BodyPart::kRightKnee, BodyPart::kRightFoot}};
  for (int side = 0; side < 2; ++side) {
    const int hip = map[leg_parts[side][0]];
    const int knee = map[leg_parts[side][1]];
    const int foot = map[leg_parts[side][2]];
    legs[side] = meter->Distance(hip, knee) + meter->Distance(knee, foot);
    if (!(legs[side] > 1e-6 * spine) || !(legs[side] > 0.0)) {
      return InvalidArgumentError(std::string("the ") + (side == 0 ? "left" : "right") +
                                  " leg (hip, knee, ankle) has zero length");
    }
  }
  return Status::Ok();
}

// The hip joints sit below the pelvis joint; that drop is part of the
// height (CMU: ~9 cm), measured along the up axis in the mean pose.
double MeanHipDrop(const BodyFrames& frames, const BodyMetrics& up) {
  return std::max(0.0, frames.hip_drop_sum(up) / frames.frames());
}

// Standing height from the measured ankle-to-head-joint length plus the
// anthropometric allowances, and the unit that makes it most typical.
Status SetHeightAndUnit(double measured, BodyMetrics* out) {
  out->height_units = measured / (1.0 - kAnkleHeightFraction - kHeadTopFraction);
  if (!std::isfinite(out->height_units) || out->height_units <= 0.0) {
    return InvalidArgumentError("body height is not a positive number");
  }
  double best_error = 0.0;
  for (const UnitCandidate& u : kUnits) {
    const double error = std::abs(std::log(out->height_units * u.metres / kTypicalHeightM));
    if (out->unit_name.empty() || error < best_error) {
      best_error = error;
      out->unit_name = u.name;
      out->metres_per_unit = u.metres;
    }
  }
  out->height_m = out->height_units * out->metres_per_unit;
  return Status::Ok();
}

// Floor: the level the lowest foot joint comes down to, as the
// kFloorPercentile of the per-frame lowest foot or toe height.
double FloorHeight(BodyFrames* frames, const BodyMetrics& up) {
  std::vector<double> lowest = frames->TakeLowestFoot(up);
  const size_t k = static_cast<size_t>(kFloorPercentile * (frames->frames() - 1));
  std::nth_element(lowest.begin(), lowest.begin() + k, lowest.end());
  return lowest[k];
}

// Up axis first (the hip drop and the floor are measured along it), then
// the spine and legs for the height and unit, then the floor.
Result<BodyMetrics> Measure(const Skeleton& skeleton, const HumanoidMap& map, BodyFrames* frames) {
  BodyMetrics out;
  CIRCUMPLEX_RETURN_IF_ERROR(FindUpAxis(*frames, &out));

  BoneMeter meter(*frames, skeleton);
  const double spine = meter.ChainLength(map[BodyPart::kHead], map[BodyPart::kPelvis]);
  double legs[2];
  CIRCUMPLEX_RETURN_IF_ERROR(MeasureLegs(&meter, map, spine, legs));
  const double hip_drop = MeanHipDrop(*frames, out);

  const double measured = 0.5 * (legs[0] + legs[1]) + hip_drop + spine;
  CIRCUMPLEX_RETURN_IF_ERROR(SetHeightAndUnit(measured, &out));
  out.floor_height_units = FloorHeight(frames, out);
  return out;
}

}  // namespace

Result<BodyMetrics> MeasureBody(const Clip& clip, const HumanoidMap& map,
                                Span<const Eigen::Vector3d> world_positions) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckMeasureInputs(clip, map, world_positions.size()));
  const size_t joints = static_cast<size_t>(clip.num_joints());
  BodyFrames frames(clip, map);
  for (int f = 0; f < clip.num_frames(); ++f) {
    frames.Add(f, world_positions.data() + static_cast<size_t>(f) * joints);
  }
  return Measure(clip.skeleton(), map, &frames);
}

Result<BodyMetrics> MeasureBody(const Clip& clip, const HumanoidMap& map) {
  CIRCUMPLEX_RETURN_IF_ERROR(CheckMeasureInputs(clip, map, std::nullopt));
  // Forward kinematics one frame at a time into a frame-sized scratch.
  const size_t joints = static_cast<size_t>(clip.num_joints());
  std::vector<Eigen::Vector3d> positions(joints);
  std::vector<Eigen::Quaterniond> rotations(joints);
  BodyFrames frames(clip, map);
  for (int f = 0; f < clip.num_frames(); ++f) {
    ComputeFramePose(clip, f, Span<Eigen::Vector3d>(positions),
                     Span<Eigen::Quaterniond>(rotations));
    frames.Add(f, positions.data());
  }
  return Measure(clip.skeleton(), map, &frames);
}

}  // namespace circumplex
