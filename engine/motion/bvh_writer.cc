// BVH writer: Clip -> RawBvh (Euler angles) -> text -> file.
//
// The writer keeps everything the reader kept: names, offsets, End Sites and
// each joint's channel list in its order, so read -> write -> read gives the
// same hierarchy and layout. Offsets and the frame time are written with the
// shortest text that reads back as the same double (std::to_chars), channel
// values with a fixed number of significant digits. The hierarchy is written
// depth first with children in index order; channel values follow that same
// order, so even a skeleton whose indices are not in depth-first order is
// written consistently.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <string>
#include <system_error>
#include <vector>

#include "engine/motion/bvh.h"
#include "engine/motion/rotation.h"

namespace circumplex {
namespace {

// Shortest round-trip form.
void AppendShortest(double v, std::string* out) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

void AppendPrecise(double v, int precision, std::string* out) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, precision);
  out->append(buf, r.ptr);
}

void AppendVector(const Eigen::Vector3d& v, std::string* out) {
  for (int i = 0; i < 3; ++i) {
    *out += ' ';
    AppendShortest(v[i], out);
  }
}

// True when `hint` can supply angles for `skeleton`: same joints with the
// same channel lists, and values for every frame it claims.
bool HintMatches(const Skeleton& skeleton, const RawBvh& hint) {
  if (hint.num_frames <= 0 || hint.skeleton.num_joints() != skeleton.num_joints()) return false;
  if (hint.values.size() < static_cast<size_t>(hint.num_frames) * hint.skeleton.num_channels()) {
    return false;
  }
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (hint.skeleton.joint(j).channels != skeleton.joint(j).channels) return false;
  }
  return true;
}

}  // namespace

RawBvh ClipToRawBvh(const Clip& clip, const RawBvh* hint) {
  RawBvh raw{clip.skeleton(), clip.frame_time_s(), clip.num_frames(), {}};
  const Skeleton& skeleton = raw.skeleton;
  const size_t channels = static_cast<size_t>(skeleton.num_channels());
  const size_t frames = static_cast<size_t>(clip.num_frames());
  raw.values.resize(frames * channels);
  const bool use_hint = hint != nullptr && HintMatches(skeleton, *hint);

  for (size_t f = 0; f < frames; ++f) {
    // Angles of the same channels in the hint (clamped to its last frame),
    // else in the frame written just before this one.
    const double* reference = nullptr;
    if (use_hint) {
      const size_t hf = std::min(f, static_cast<size_t>(hint->num_frames) - 1);
      reference = hint->values.data() + hf * channels;
    } else if (f > 0) {
      reference = raw.values.data() + (f - 1) * channels;
    }
    double* out = raw.values.data() + f * channels;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      // `out` and `reference` both point at joint j's first channel.
      const std::vector<ChannelType>& layout = skeleton.joint(j).channels;
      const Eigen::Vector3d& translation = clip.local_translation(static_cast<int>(f), j);
      double hint_deg[3] = {0.0, 0.0, 0.0};
      int rotation_index[3] = {0, 0, 0};  // channel index of each angle
      int num_angles = 0;
      for (size_t c = 0; c < layout.size(); ++c) {
        if (IsPositionChannel(layout[c])) {
          out[c] = translation[static_cast<int>(ChannelAxis(layout[c]))];
        } else {
          if (reference != nullptr) hint_deg[num_angles] = reference[c];
          rotation_index[num_angles++] = static_cast<int>(c);
        }
      }
      if (num_angles > 0) {
        double angles_deg[3];
        QuaternionToEuler(clip.local_rotation(static_cast<int>(f), j), skeleton.euler_order(j),
                          reference != nullptr ? hint_deg : nullptr, angles_deg);
        for (int a = 0; a < num_angles; ++a) out[rotation_index[a]] = angles_deg[a];
      }
      out += layout.size();
      if (reference != nullptr) reference += layout.size();
    }
  }
  return raw;
}

std::string FormatBvh(const RawBvh& raw, int precision) {
  precision = std::clamp(precision, 1, 17);
  const Skeleton& skeleton = raw.skeleton;
  const int joints = skeleton.num_joints();
  std::vector<std::vector<int>> children(joints);
  for (int j = 1; j < joints; ++j) children[skeleton.parent(j)].push_back(j);
  // Where each joint's values start in a RawBvh row.
  std::vector<size_t> first_channel(joints + 1, 0);
  for (int j = 0; j < joints; ++j) {
    first_channel[j + 1] = first_channel[j] + skeleton.joint(j).channels.size();
  }

  std::string out = "HIERARCHY\n";
  std::vector<int> write_order;  // joints in the order written
  write_order.reserve(joints);
  // Depth-first without recursion: (joint, next child to visit).
  std::vector<std::pair<int, size_t>> stack;
  auto open_joint = [&](int j) {
    const std::string indent(stack.size(), '\t');
    const JointDesc& joint = skeleton.joint(j);
    out += indent + (j == 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + indent + "{\n";
    out += indent + "\tOFFSET";
    AppendVector(joint.offset, &out);
    out += "\n" + indent + "\tCHANNELS " + std::to_string(joint.channels.size());
    for (ChannelType c : joint.channels) {
      out += ' ';
      out += ChannelTypeName(c);
    }
    out += '\n';
    write_order.push_back(j);
    stack.emplace_back(j, 0);
  };
  if (joints > 0) open_joint(0);
  while (!stack.empty()) {
    auto& [j, next] = stack.back();
    if (next < children[j].size()) {
      open_joint(children[j][next++]);  // may reallocate `stack`: no use of j/next after
      continue;
    }
    const std::string indent(stack.size() - 1, '\t');
    if (const auto& end_site = skeleton.joint(j).end_site) {
      out += indent + "\tEnd Site\n" + indent + "\t{\n" + indent + "\t\tOFFSET";
      AppendVector(*end_site, &out);
      out += "\n" + indent + "\t}\n";
    }
    out += indent + "}\n";
    stack.pop_back();
  }

  // A RawBvh with fewer values than frames (not one ParseBvh or ClipToRawBvh
  // makes) is written with the frames it has, so the text stays readable.
  const size_t channels = static_cast<size_t>(skeleton.num_channels());
  size_t frames = static_cast<size_t>(std::max(raw.num_frames, 0));
  if (channels > 0) frames = std::min(frames, raw.values.size() / channels);
  out += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ";
  AppendShortest(raw.frame_time_s, &out);
  out += '\n';
  out.reserve(out.size() + frames * channels * (precision + 8));
  for (size_t f = 0; f < frames; ++f) {
    const double* row = raw.values.data() + f * channels;
    bool first = true;
    for (int j : write_order) {
      for (size_t c = first_channel[j]; c < first_channel[j + 1]; ++c) {
        if (!first) out += ' ';
        first = false;
        AppendPrecise(row[c], precision, &out);
      }
    }
    out += '\n';
  }
  return out;
}

Status WriteBvhFile(const std::string& path, const RawBvh& raw) {
  const std::string text = FormatBvh(raw);
  auto io_error = [&](const std::string& what, int err) {
    const std::string message =
        what + " " + path + ": " + std::error_code(err, std::generic_category()).message();
    if (err == ENOENT || err == ENOTDIR) return NotFoundError(message);
    return Status(StatusCode::kUnavailable, message);
  };
  // The temporary lives beside the target so rename() stays on one file
  // system and replaces the target atomically.
  std::string temp = path + ".tmp.XXXXXX";
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) return io_error("cannot create a temporary file for", errno);
  auto fail = [&](const std::string& what) {
    const int err = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    return io_error(what, err);
  };
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fail("cannot write");
    done += static_cast<size_t>(n);
  }
  // mkstemp creates 0600; a written clip is an ordinary readable file.
  if (::fchmod(fd, 0644) != 0) return fail("cannot set permissions of");
  if (::fsync(fd) != 0) return fail("cannot flush");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return io_error("cannot close", err);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return io_error("cannot rename the temporary file to", err);
  }
  return Status::Ok();
}

}  // namespace circumplex
