// BVH reader: ParseBvh (untrusted text -> RawBvh), BuildClip (RawBvh -> Clip)
// and the file helpers.
//
// The HIERARCHY section is small (at most a few thousand tokens), so it is
// read by a token scanner that tracks line numbers for error messages. The
// MOTION section is nearly all of a file's bytes, so it has its own loop over
// raw pointers: one std::from_chars per value, straight into a buffer sized
// once, no allocation per value or line. That loop is what the >= 100 MB/s
// target of bench/bvh_parse_bench.cc measures.
//
// Conventions of the messages: "<source>:<line>: ..." with lines counted from
// 1 and frames counted from 0 ("frame 0" is the first line after
// "Frame Time:"). Malformed text is kInvalidArgument (reason kBadBvh); input
// that is well formed but exceeds a BvhLimits bound is kOutOfRange, with the
// reason naming which kind of limit (bytes, joints, frames).
//
// Leniency (what real exporters write): any mix of spaces, tabs, CR and LF,
// blank lines anywhere, a UTF-8 byte-order mark, "End Site" or "End site",
// "ROOT Hips {" with the brace on the name's line, joint names containing
// spaces (the name is the rest of the line), numbers like ".0083333", "+1",
// "5.1072e-06", and underflowing numbers such as "1e-400" (read as 0).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <system_error>
#include <unordered_map>

#include "engine/motion/bvh.h"
#include "engine/motion/rotation.h"

namespace circumplex {
namespace {

// Bytes that separate tokens on a line ('\n' is handled separately because it
// advances the line count and ends a frame).
constexpr bool IsBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
constexpr bool IsSpace(char c) { return IsBlank(c) || c == '\n'; }

// A token for an error message: at most 40 bytes, non-printable bytes as
// \xNN, so hostile input cannot flood or garble a log line.
std::string Quote(std::string_view token) {
  if (token.empty()) return "end of input";
  constexpr size_t kMaxShown = 40;
  std::string out = "'";
  for (size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    }
  }
  if (token.size() > kMaxShown) out += "...";
  out += "'";
  return out;
}

// Shortest text that reads back as `v` ("0.04", not "0.040000").
std::string Shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

enum class NumberError { kOk, kNotANumber, kNotFinite };

// Parses a whole token [first, last) as a double. Accepts a leading '+'
// (which from_chars does not) and maps underflow to zero; overflow, NaN and
// infinities are kNotFinite. Returns where the number ended in *stop.
NumberError ParseDouble(const char* first, const char* last, double* value, const char** stop) {
  const char* p = first;
  if (p < last && *p == '+' && p + 1 < last && p[1] != '-' && p[1] != '+') ++p;
  auto [ptr, ec] = std::from_chars(p, last, *value);
  *stop = ptr;
  if (ec == std::errc::result_out_of_range) {
    // from_chars does not say which way; a negative exponent means the value
    // is too small to represent, which for angles and lengths is zero.
    bool underflow = false;
    for (const char* q = p; q + 1 < ptr; ++q) {
      if ((*q == 'e' || *q == 'E') && q[1] == '-') underflow = true;
    }
    if (!underflow) return NumberError::kNotFinite;
    *value = 0.0;
  } else if (ec != std::errc()) {
    return NumberError::kNotANumber;
  }
  if (ptr < last && !IsSpace(*ptr)) return NumberError::kNotANumber;
  if (!std::isfinite(*value)) return NumberError::kNotFinite;
  return NumberError::kOk;
}

bool ChannelFromName(std::string_view name, ChannelType* type) {
  static constexpr ChannelType kAll[] = {ChannelType::kXposition, ChannelType::kYposition,
                                         ChannelType::kZposition, ChannelType::kXrotation,
                                         ChannelType::kYrotation, ChannelType::kZrotation};
  for (ChannelType t : kAll) {
    if (name == ChannelTypeName(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

// Tokens of the hierarchy grammar, used to tell "CHANNELS 3 lists too few
// names" from "unknown channel name".
bool IsKeyword(std::string_view t) {
  return t.empty() || t == "JOINT" || t == "End" || t == "OFFSET" || t == "CHANNELS" || t == "}" ||
         t == "{" || t == "ROOT" || t == "MOTION";
}

// Whitespace-separated tokens with line tracking, for the hierarchy and the
// MOTION header.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  // The next run of non-whitespace bytes, or empty at the end of input.
  // Afterwards line() is the token's line; at the end of input it stays the
  // line of the last token, where the reader of a message expects more.
  std::string_view Next() {
    int newlines = 0;
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++newlines;
      ++pos_;
    }
    if (pos_ < text_.size()) line_ += newlines;
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  // The rest of the current line without surrounding blanks; stops before
  // the '\n'.
  std::string_view RestOfLine() {
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view rest = text_.substr(start, pos_ - start);
    while (!rest.empty() && IsBlank(rest.front())) rest.remove_prefix(1);
    while (!rest.empty() && IsBlank(rest.back())) rest.remove_suffix(1);
    return rest;
  }

  void Skip(size_t n) { pos_ = std::min(text_.size(), pos_ + n); }
  size_t pos() const { return pos_; }
  int line() const { return line_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

class Parser {
 public:
  Parser(std::string_view text, std::string_view source, const BvhLimits& limits)
      : text_(text), source_(source), limits_(limits), scan_(text) {}

  Result<RawBvh> Run();

 private:
  // A joint whose '{' has been read and whose '}' has not.
  struct Open {
    int joint;
    int line;  // of its ROOT/JOINT keyword
    bool has_offset = false;
    bool has_channels = false;
    int channels_line = 0;
  };

  Status Error(StatusCode code, int line, const std::string& what) const {
    return Status(code, std::string(source_) + ":" + std::to_string(line) + ": " + what);
  }
  Status Invalid(int line, const std::string& what) const {
    return Error(StatusCode::kInvalidArgument, line, what);
  }
  Status Expected(int line, const std::string& what, std::string_view got) const {
    return Invalid(line, "expected " + what + ", got " + Quote(got));
  }
  Status OverLimit(ErrorReason reason, int line, const std::string& what) const {
    return Error(StatusCode::kOutOfRange, line, what).WithReason(reason);
  }

  Status ParseHierarchy();
  Status OpenJoint(std::string_view keyword, int line);
  Status ReadOffset(Eigen::Vector3d* offset);
  Status ReadNumber(const char* what, double* value);
  Status ReadChannels(Open* open, int line);
  Status ReadEndSite(Open* open, int line);
  Status ParseMotionHeader(RawBvh* raw, int* frames_line);
  Status ParseFrames(RawBvh* raw, int frames_line);

  std::string_view text_;
  std::string_view source_;
  const BvhLimits& limits_;
  Scanner scan_;
  std::vector<JointDesc> joints_;
  std::vector<Open> stack_;
  std::unordered_map<std::string, int> name_lines_;  // joint name -> line
  int root_line_ = 0;
};

Status Parser::OpenJoint(std::string_view keyword, int line) {
  std::string_view name = scan_.RestOfLine();
  bool brace_on_name_line = false;
  if (!name.empty() && name.back() == '{') {
    name.remove_suffix(1);
    while (!name.empty() && IsBlank(name.back())) name.remove_suffix(1);
    brace_on_name_line = true;
  }
  if (name.empty()) {
    return Invalid(line,
                   "expected a joint name after " + std::string(keyword) + ", got end of line");
  }
  if (name.size() > static_cast<size_t>(std::max(0, limits_.max_name_length))) {
    return OverLimit(ErrorReason::kSkeletonTooLarge, line,
                     "joint name of " + std::to_string(name.size()) +
                         " bytes exceeds the limit of " + std::to_string(limits_.max_name_length));
  }
  if (name.find_first_of("{}") != std::string_view::npos) {
    return Expected(line, "a joint name without braces", name);
  }
  const int max_joints = std::min(limits_.max_joints, Skeleton::kMaxJoints);
  if (static_cast<int>(joints_.size()) >= max_joints) {
    return OverLimit(ErrorReason::kSkeletonTooLarge, line,
                     "more than " + std::to_string(max_joints) + " joints");
  }
  if (static_cast<int>(stack_.size()) >= limits_.max_depth) {
    return OverLimit(ErrorReason::kSkeletonTooLarge, line,
                     "joints nested deeper than the limit of " + std::to_string(limits_.max_depth));
  }
  auto [it, inserted] = name_lines_.emplace(std::string(name), line);
  if (!inserted) {
    return Invalid(line, "duplicate joint name " + Quote(name) + " (first at line " +
                             std::to_string(it->second) + ")");
  }
  JointDesc joint;
  joint.name = std::string(name);
  joint.parent = stack_.empty() ? -1 : stack_.back().joint;
  joints_.push_back(std::move(joint));
  stack_.push_back(Open{static_cast<int>(joints_.size()) - 1, line});
  if (!brace_on_name_line) {
    const std::string_view brace = scan_.Next();
    if (brace != "{") {
      return Expected(scan_.line(), "'{' after " + std::string(keyword) + " " + Quote(name), brace);
    }
  }
  return Status::Ok();
}

Status Parser::ReadNumber(const char* what, double* value) {
  const std::string_view tok = scan_.Next();
  const char* stop;
  switch (ParseDouble(tok.data(), tok.data() + tok.size(), value, &stop)) {
    case NumberError::kOk: return Status::Ok();
    case NumberError::kNotFinite:
      return Expected(scan_.line(), std::string("a finite number for ") + what, tok);
    case NumberError::kNotANumber: break;
  }
  return Expected(scan_.line(), std::string("a number for ") + what, tok);
}

Status Parser::ReadOffset(Eigen::Vector3d* offset) {
  static const char* const kWhat[3] = {"OFFSET x", "OFFSET y", "OFFSET z"};
  for (int i = 0; i < 3; ++i) {
    CIRCUMPLEX_RETURN_IF_ERROR(ReadNumber(kWhat[i], &(*offset)[i]));
  }
  return Status::Ok();
}

Status Parser::ReadChannels(Open* open, int line) {
  const std::string& name = joints_[open->joint].name;
  if (open->has_channels) {
    return Invalid(line, "second CHANNELS in joint " + Quote(name) + " (first at line " +
                             std::to_string(open->channels_line) + ")");
  }
  open->has_channels = true;
  open->channels_line = line;
  const std::string_view count_tok = scan_.Next();
  int count = -1;
  auto [ptr, ec] = std::from_chars(count_tok.data(), count_tok.data() + count_tok.size(), count);
  if (ec != std::errc() || ptr != count_tok.data() + count_tok.size() || count < 0 || count > 6) {
    return Expected(scan_.line(), "a channel count from 0 to 6", count_tok);
  }
  std::vector<ChannelType>& channels = joints_[open->joint].channels;
  bool seen[6] = {false, false, false, false, false, false};
  for (int i = 0; i < count; ++i) {
    const std::string_view tok = scan_.Next();
    ChannelType type;
    if (!ChannelFromName(tok, &type)) {
      if (IsKeyword(tok)) {
        return Invalid(scan_.line(), "CHANNELS " + std::to_string(count) + " of joint " +
                                         Quote(name) + " lists only " + std::to_string(i) +
                                         " channel names, then " + Quote(tok));
      }
      return Expected(scan_.line(),
                      "a channel name (Xposition, Yposition, Zposition, Xrotation, "
                      "Yrotation or Zrotation)",
                      tok);
    }
    if (seen[static_cast<int>(type)]) {
      return Invalid(scan_.line(), "channel " + std::string(ChannelTypeName(type)) +
                                       " repeated in joint " + Quote(name));
    }
    seen[static_cast<int>(type)] = true;
    channels.push_back(type);
  }
  return Status::Ok();
}

Status Parser::ReadEndSite(Open* open, int line) {
  const std::string_view site = scan_.Next();
  if (site != "Site" && site != "site") return Expected(scan_.line(), "'Site' after 'End'", site);
  JointDesc& joint = joints_[open->joint];
  if (joint.end_site) {
    return Invalid(line, "second End Site in joint " + Quote(joint.name));
  }
  std::string_view tok = scan_.Next();
  if (tok != "{") return Expected(scan_.line(), "'{' after End Site", tok);
  tok = scan_.Next();
  if (tok != "OFFSET") return Expected(scan_.line(), "OFFSET in End Site", tok);
  Eigen::Vector3d offset;
  CIRCUMPLEX_RETURN_IF_ERROR(ReadOffset(&offset));
  tok = scan_.Next();
  if (tok != "}") return Expected(scan_.line(), "'}' closing End Site", tok);
  joint.end_site = offset;
  return Status::Ok();
}

Status Parser::ParseHierarchy() {
  std::string_view tok = scan_.Next();
  if (tok.empty()) return Invalid(1, "empty input, expected HIERARCHY");
  if (tok != "HIERARCHY") return Expected(scan_.line(), "HIERARCHY", tok);
  tok = scan_.Next();
  if (tok != "ROOT") return Expected(scan_.line(), "ROOT", tok);
  root_line_ = scan_.line();
  CIRCUMPLEX_RETURN_IF_ERROR(OpenJoint("ROOT", root_line_));

  while (!stack_.empty()) {
    tok = scan_.Next();
    const int line = scan_.line();
    Open& open = stack_.back();
    const std::string& name = joints_[open.joint].name;
    if (tok == "OFFSET") {
      if (open.has_offset) return Invalid(line, "second OFFSET in joint " + Quote(name));
      open.has_offset = true;
      CIRCUMPLEX_RETURN_IF_ERROR(ReadOffset(&joints_[open.joint].offset));
    } else if (tok == "CHANNELS") {
      CIRCUMPLEX_RETURN_IF_ERROR(ReadChannels(&open, line));
    } else if (tok == "JOINT" || tok == "End" || tok == "}") {
      if (!open.has_offset) {
        return Expected(line, "OFFSET in joint " + Quote(name), tok);
      }
      if (tok == "JOINT") {
        CIRCUMPLEX_RETURN_IF_ERROR(OpenJoint("JOINT", line));
      } else if (tok == "End") {
        CIRCUMPLEX_RETURN_IF_ERROR(ReadEndSite(&open, line));
      } else {
        stack_.pop_back();
      }
    } else if (tok.empty() || tok == "MOTION") {
      return Expected(line,
                      "'}' closing joint " + Quote(name) + " (opened at line " +
                          std::to_string(open.line) + ")",
                      tok);
    } else if (tok == "ROOT") {
      return Invalid(line, "more than one ROOT (first at line " + std::to_string(root_line_) +
                               "); expected JOINT inside joint " + Quote(name));
    } else {
      ChannelType type;
      if (open.has_channels && ChannelFromName(tok, &type)) {
        return Invalid(line, "CHANNELS at line " + std::to_string(open.channels_line) +
                                 " lists more channel names than its count: " + Quote(tok));
      }
      return Expected(line, "OFFSET, CHANNELS, JOINT, End Site or '}' in joint " + Quote(name),
                      tok);
    }
  }
  return Status::Ok();
}

Status Parser::ParseMotionHeader(RawBvh* raw, int* frames_line) {
  std::string_view tok = scan_.Next();
  if (tok == "ROOT") {
    return Invalid(scan_.line(),
                   "more than one ROOT (first at line " + std::to_string(root_line_) + ")");
  }
  if (tok == "}") {
    return Invalid(scan_.line(), "unbalanced '}': the hierarchy was already closed");
  }
  if (tok != "MOTION") return Expected(scan_.line(), "MOTION", tok);

  tok = scan_.Next();
  if (tok != "Frames:") return Expected(scan_.line(), "'Frames:'", tok);
  tok = scan_.Next();
  *frames_line = scan_.line();
  int64_t frames = -1;
  auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), frames);
  if (ec == std::errc::result_out_of_range && !tok.empty() && tok[0] != '-') {
    frames = INT64_MAX;  // a huge count: let the limit below say so
  } else if (ec != std::errc() || ptr != tok.data() + tok.size() || frames < 0) {
    return Expected(*frames_line, "a non-negative frame count after 'Frames:'", tok);
  }
  if (frames > limits_.max_frames) {
    // The token, not `frames`, which is clamped; Quote bounds its length.
    return OverLimit(ErrorReason::kClipTooLong, *frames_line,
                     "Frames: " + Quote(tok) + " exceeds the limit of " +
                         std::to_string(limits_.max_frames) + " frames");
  }
  raw->num_frames = static_cast<int>(frames);

  tok = scan_.Next();
  if (tok != "Frame") return Expected(scan_.line(), "'Frame Time:'", tok);
  tok = scan_.Next();
  if (tok != "Time:") return Expected(scan_.line(), "'Time:' after 'Frame'", tok);
  tok = scan_.Next();
  const int time_line = scan_.line();
  double frame_time_s = 0.0;
  const char* stop;
  if (ParseDouble(tok.data(), tok.data() + tok.size(), &frame_time_s, &stop) != NumberError::kOk) {
    return Expected(time_line, "a finite number of seconds after 'Frame Time:'", tok);
  }
  if (frame_time_s <= 0.0) {
    return Invalid(time_line, "frame time must be positive, got " + Quote(tok));
  }
  if (frame_time_s < limits_.min_frame_time_s || frame_time_s > limits_.max_frame_time_s) {
    return Invalid(time_line, "frame time " + Shortest(frame_time_s) + " s is out of range [" +
                                  Shortest(limits_.min_frame_time_s) + ", " +
                                  Shortest(limits_.max_frame_time_s) + "] s");
  }
  raw->frame_time_s = frame_time_s;
  const std::string_view rest = scan_.RestOfLine();
  if (!rest.empty()) return Expected(time_line, "end of line after the frame time", rest);
  return Status::Ok();
}

Status Parser::ParseFrames(RawBvh* raw, int frames_line) {
  const int channels = raw->skeleton.num_channels();
  const int frames = raw->num_frames;
  const int64_t num_values = static_cast<int64_t>(frames) * channels;
  if (num_values > limits_.max_values) {
    return OverLimit(ErrorReason::kClipTooLong, frames_line,
                     std::to_string(frames) + " frames of " + std::to_string(channels) +
                         " channels exceed the limit of " + std::to_string(limits_.max_values) +
                         " values");
  }
  // Every value takes at least one digit and one separator (the last needs
  // no separator), so a count the remaining bytes cannot hold is refused
  // before anything is allocated.
  const size_t remaining = text_.size() - scan_.pos();
  if (num_values > 0 && static_cast<uint64_t>(num_values) * 2 - 1 > remaining) {
    return Invalid(frames_line, "Frames: " + std::to_string(frames) + " needs at least " +
                                    std::to_string(num_values) + " values but only " +
                                    std::to_string(remaining) +
                                    " bytes follow: the file is truncated");
  }
  raw->values.resize(static_cast<size_t>(num_values));

  const char* p = text_.data() + scan_.pos();
  const char* const end = text_.data() + text_.size();
  int line = scan_.line();
  if (channels == 0) {
    // No values: frame lines would be empty, so only blank text may follow.
    for (; p < end; ++p) {
      if (*p == '\n') ++line;
      if (!IsSpace(*p)) {
        return Invalid(line, "the skeleton has no channels, so frame lines must be empty; got " +
                                 Quote(std::string_view(p, std::min<size_t>(end - p, 40))));
      }
    }
    return Status::Ok();
  }

  double* row = raw->values.data();
  int frame = 0;
  int last_line = line;  // of the last frame read, for "truncated"
  while (true) {
    while (p < end && IsSpace(*p)) {
      if (*p == '\n') ++line;
      ++p;
    }
    if (p == end) break;
    last_line = line;
    if (frame == frames) {
      return Invalid(line, "more frame lines than the " + std::to_string(frames) +
                               " declared by 'Frames:' at line " + std::to_string(frames_line));
    }
    int got = 0;
    while (true) {
      // p is at the first byte of a token.
      if (got == channels) {
        // Count the rest of the line for the message.
        while (p < end && *p != '\n') {
          if (!IsBlank(*p) && (IsBlank(p[-1]))) ++got;
          ++p;
        }
        return Invalid(line, "frame " + std::to_string(frame) + ": expected " +
                                 std::to_string(channels) + " values, got " + std::to_string(got));
      }
      const char* stop;
      const NumberError err = ParseDouble(p, end, &row[got], &stop);
      if (err != NumberError::kOk) {
        const char* tok_end = p;
        while (tok_end < end && !IsSpace(*tok_end)) ++tok_end;
        return Expected(
            line,
            std::string(err == NumberError::kNotFinite ? "a finite number" : "a number") +
                " in frame " + std::to_string(frame),
            std::string_view(p, tok_end - p));
      }
      ++got;
      p = stop;
      while (p < end && IsBlank(*p)) ++p;
      if (p == end || *p == '\n') break;
    }
    if (got != channels) {
      return Invalid(line, "frame " + std::to_string(frame) + ": expected " +
                               std::to_string(channels) + " values, got " + std::to_string(got));
    }
    row += channels;
    ++frame;
  }
  if (frame < frames) {
    return Invalid(last_line, "expected " + std::to_string(frames) + " frames ('Frames:' at line " +
                                  std::to_string(frames_line) + "), got " + std::to_string(frame) +
                                  ": the file is truncated");
  }
  return Status::Ok();
}

Result<RawBvh> Parser::Run() {
  if (text_.size() > limits_.max_bytes) {
    return OverLimit(ErrorReason::kBvhTextTooLarge, 1,
                     "input of " + std::to_string(text_.size()) + " bytes exceeds the limit of " +
                         std::to_string(limits_.max_bytes));
  }
  if (text_.size() >= 3 && text_.substr(0, 3) == "\xEF\xBB\xBF") scan_.Skip(3);  // UTF-8 BOM
  CIRCUMPLEX_RETURN_IF_ERROR(ParseHierarchy());
  Result<Skeleton> skeleton = Skeleton::Create(std::move(joints_));
  // The checks above cover Create's, so this only fires if they drift apart.
  if (!skeleton.ok()) return skeleton.status().WithContext(std::string(source_));
  RawBvh raw{std::move(skeleton).value(), 0.0, 0, {}};
  int frames_line = 0;
  CIRCUMPLEX_RETURN_IF_ERROR(ParseMotionHeader(&raw, &frames_line));
  CIRCUMPLEX_RETURN_IF_ERROR(ParseFrames(&raw, frames_line));
  return raw;
}

}  // namespace

Result<RawBvh> ParseBvh(std::string_view text, std::string_view source, const BvhLimits& limits) {
  Result<RawBvh> raw = Parser(text, source, limits).Run();
  // Every malformation is a BAD_BVH, including those the skeleton finds.
  if (!raw.ok() && raw.status().reason() == ErrorReason::kUnspecified) {
    return raw.status().WithReason(ErrorReason::kBadBvh);
  }
  return raw;
}

Result<Clip> BuildClip(const RawBvh& raw) {
  const Skeleton& skeleton = raw.skeleton;
  const int joints = skeleton.num_joints();
  const size_t channels = static_cast<size_t>(skeleton.num_channels());
  if (raw.num_frames < 0 || raw.values.size() != static_cast<size_t>(raw.num_frames) * channels) {
    return InvalidArgumentError("RawBvh holds " + std::to_string(raw.values.size()) +
                                " values, expected " + std::to_string(raw.num_frames) +
                                " frames x " + std::to_string(channels) + " channels");
  }
  const size_t frames = static_cast<size_t>(raw.num_frames);
  std::vector<Eigen::Quaterniond> rotations(frames * joints);
  std::vector<Eigen::Vector3d> translations(frames * skeleton.num_translated_joints());
  for (size_t f = 0; f < frames; ++f) {
    const double* value = raw.values.data() + f * channels;
    for (int j = 0; j < joints; ++j) {
      const JointDesc& joint = skeleton.joint(j);
      double angles_deg[3] = {0.0, 0.0, 0.0};
      int num_angles = 0;
      // Position channels replace the offset's component on their axis;
      // the others keep the offset (see clip.h).
      Eigen::Vector3d translation = joint.offset;
      for (ChannelType c : joint.channels) {
        if (IsPositionChannel(c)) {
          translation[static_cast<int>(ChannelAxis(c))] = *value;
        } else {
          angles_deg[num_angles++] = *value;
        }
        ++value;
      }
      rotations[f * joints + j] = EulerToQuaternion(skeleton.euler_order(j), angles_deg);
      const int slot = skeleton.translation_slot(j);
      if (slot >= 0) translations[f * skeleton.num_translated_joints() + slot] = translation;
    }
  }
  return Clip::Create(skeleton, raw.frame_time_s, raw.num_frames, std::move(rotations),
                      std::move(translations));
}

Result<RawBvh> ReadBvhFile(const std::string& path, const BvhLimits& limits) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    const std::string why = std::error_code(err, std::generic_category()).message();
    if (err == ENOENT || err == ENOTDIR) return NotFoundError("cannot open " + path + ": " + why);
    return FailedPreconditionError("cannot open " + path + ": " + why);
  }
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return InvalidArgumentError(path + ": not a regular file");
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size > limits.max_bytes) {
    ::close(fd);
    return OutOfRangeError(path + ": file of " + std::to_string(size) +
                           " bytes exceeds the limit of " + std::to_string(limits.max_bytes))
        .WithReason(ErrorReason::kBvhTextTooLarge);
  }
  // One spare byte detects a file that grew since fstat.
  std::string text(static_cast<size_t>(size) + 1, '\0');
  size_t have = 0;
  while (have < text.size()) {
    const ssize_t n = ::read(fd, text.data() + have, text.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::error_code(errno, std::generic_category()).message();
      ::close(fd);
      return DataLossError("cannot read " + path + ": " + why);
    }
    if (n == 0) break;
    have += static_cast<size_t>(n);
  }
  ::close(fd);
  if (have > size) return FailedPreconditionError(path + ": file grew while being read");
  text.resize(have);
  return ParseBvh(text, path, limits);
}

Result<Clip> LoadBvhClip(const std::string& path, const BvhLimits& limits) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(RawBvh raw, ReadBvhFile(path, limits));
  Result<Clip> clip = BuildClip(raw);
  if (!clip.ok()) return clip.status().WithContext(path);
  return clip;
}

}  // namespace circumplex
