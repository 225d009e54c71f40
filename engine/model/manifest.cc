#include "engine/model/manifest.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>
#include <tuple>

namespace circumplex {
namespace {

constexpr std::array<const char*, 5> kColumns = {"file", "group", "label", "valence", "arousal"};
// A manifest is a few KB; anything huge is not a manifest.
constexpr size_t kMaxManifestBytes = size_t{64} << 20;
// Labels may sit on the circle; allow rounding in the written coordinates.
constexpr double kUnitDiskSlack = 1e-3;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> SplitCommas(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(Trim(line.substr(start)));
      return out;
    }
    out.push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

bool ParseDouble(std::string_view s, double* out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(*out);
}

std::string Where(std::string_view source, int line) {
  return std::string(source) + ":" + std::to_string(line);
}

std::string FormatPoint(double v, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%g, %g)", v, a);
  return buf;
}

}  // namespace

int Manifest::GroupIndex(const std::string& group) const {
  for (size_t i = 0; i < groups.size(); ++i) {
    if (groups[i] == group) return static_cast<int>(i);
  }
  return -1;
}

int Manifest::LabelIndex(const std::string& label) const {
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == label) return static_cast<int>(i);
  }
  return -1;
}

uint64_t Fnv1a64(std::string_view bytes, uint64_t seed) {
  uint64_t h = seed;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string FormatHash(uint64_t hash) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

namespace {

// Parser state carried from line to line.
struct ManifestState {
  std::array<int, kColumns.size()> column_of;  // field index per column
  size_t num_fields = 0;
  bool have_header = false;
  // First line of each label and file, for consistency and duplicate errors.
  std::map<std::string, size_t> label_first_entry;
  std::map<std::string, int> file_first_line;

  ManifestState() { column_of.fill(-1); }
};

// The header line: maps each of the five columns to its field; every column
// must appear exactly once and nothing else may.
Status ParseHeader(const std::vector<std::string_view>& fields, std::string_view source,
                   int line_no, ManifestState* state) {
  for (size_t f = 0; f < fields.size(); ++f) {
    size_t c = 0;
    while (c < kColumns.size() && fields[f] != kColumns[c]) ++c;
    if (c == kColumns.size()) {
      return InvalidArgumentError(Where(source, line_no) + ": unknown column '" +
                                  std::string(fields[f]) +
                                  "' (expected file,group,label,valence,arousal)");
    }
    if (state->column_of[c] >= 0) {
      return InvalidArgumentError(Where(source, line_no) + ": column '" + kColumns[c] +
                                  "' appears twice");
    }
    state->column_of[c] = static_cast<int>(f);
  }
  for (size_t c = 0; c < kColumns.size(); ++c) {
    if (state->column_of[c] < 0) {
      return InvalidArgumentError(Where(source, line_no) + ": missing column '" + kColumns[c] +
                                  "'");
    }
  }
  state->num_fields = fields.size();
  state->have_header = true;
  return Status::Ok();
}

// The fields of one clip line (as many as the header has) on their own:
// non-empty names, numeric coordinates inside the unit disk. Fills *e but
// its path.
Status ParseEntryFields(const std::vector<std::string_view>& fields, std::string_view source,
                        int line_no, const ManifestState& state, ManifestEntry* e) {
  e->line = line_no;
  e->file = std::string(fields[state.column_of[0]]);
  e->group = std::string(fields[state.column_of[1]]);
  e->label = std::string(fields[state.column_of[2]]);
  for (const char* what : {"file", "group", "label"}) {
    const std::string& v = what[0] == 'f' ? e->file : what[0] == 'g' ? e->group : e->label;
    if (v.empty()) {
      return InvalidArgumentError(Where(source, line_no) + ": empty " + what);
    }
  }
  const std::string_view valence_text = fields[state.column_of[3]];
  const std::string_view arousal_text = fields[state.column_of[4]];
  if (!ParseDouble(valence_text, &e->valence)) {
    return InvalidArgumentError(Where(source, line_no) + ": valence '" + std::string(valence_text) +
                                "' is not a number");
  }
  if (!ParseDouble(arousal_text, &e->arousal)) {
    return InvalidArgumentError(Where(source, line_no) + ": arousal '" + std::string(arousal_text) +
                                "' is not a number");
  }
  if (std::hypot(e->valence, e->arousal) > 1.0 + kUnitDiskSlack) {
    return InvalidArgumentError(Where(source, line_no) + ": point " +
                                FormatPoint(e->valence, e->arousal) +
                                " lies outside the unit disk");
  }
  return Status::Ok();
}

// Adds a parsed entry: refuses a file listed twice and a label whose point
// differs from its first line's, records new labels and groups in order of
// first appearance, and resolves the path against base_dir.
Status AddEntry(ManifestEntry e, std::string_view source, const std::string& base_dir,
                ManifestState* state, Manifest* manifest) {
  const int line_no = e.line;
  const auto [file_it, new_file] = state->file_first_line.emplace(e.file, line_no);
  if (!new_file) {
    return InvalidArgumentError(Where(source, line_no) + ": file '" + e.file +
                                "' already listed at line " + std::to_string(file_it->second));
  }
  const auto [label_it, new_label] =
      state->label_first_entry.emplace(e.label, manifest->entries.size());
  if (!new_label) {
    const ManifestEntry& first = manifest->entries[label_it->second];
    if (first.valence != e.valence || first.arousal != e.arousal) {
      return InvalidArgumentError(Where(source, line_no) + ": label '" + e.label + "' has point " +
                                  FormatPoint(e.valence, e.arousal) + " here but " +
                                  FormatPoint(first.valence, first.arousal) + " at line " +
                                  std::to_string(first.line));
    }
  } else {
    manifest->labels.push_back(e.label);
  }
  if (manifest->GroupIndex(e.group) < 0) manifest->groups.push_back(e.group);
  const std::filesystem::path p(e.file);
  e.path = (p.is_absolute() || base_dir.empty())
               ? e.file
               : (std::filesystem::path(base_dir) / p).lexically_normal().string();
  manifest->entries.push_back(std::move(e));
  return Status::Ok();
}

// One non-blank, non-comment line: the header if none was read yet, else a
// clip entry.
Status ParseLine(std::string_view line, int line_no, std::string_view source,
                 const std::string& base_dir, const ManifestRequirements& requirements,
                 ManifestState* state, Manifest* manifest) {
  const std::vector<std::string_view> fields = SplitCommas(line);
  if (!state->have_header) return ParseHeader(fields, source, line_no, state);
  if (fields.size() != state->num_fields) {
    return InvalidArgumentError(Where(source, line_no) + ": expected " +
                                std::to_string(state->num_fields) + " fields, got " +
                                std::to_string(fields.size()));
  }
  if (static_cast<int>(manifest->entries.size()) >= requirements.max_entries) {
    return InvalidArgumentError(Where(source, line_no) + ": more than " +
                                std::to_string(requirements.max_entries) + " clips");
  }
  ManifestEntry e;
  CIRCUMPLEX_RETURN_IF_ERROR(ParseEntryFields(fields, source, line_no, *state, &e));
  return AddEntry(std::move(e), source, base_dir, state, manifest);
}

// Every group and label has enough clips; reported at the first line of the
// offender.
Status CheckClipCounts(const Manifest& manifest, std::string_view source,
                       const ManifestRequirements& requirements) {
  for (const auto& [names, min_clips, what] :
       {std::make_tuple(&manifest.groups, requirements.min_clips_per_group, "group"),
        std::make_tuple(&manifest.labels, requirements.min_clips_per_label, "label")}) {
    for (const std::string& name : *names) {
      int count = 0;
      int first_line = 0;
      for (const ManifestEntry& e : manifest.entries) {
        const std::string& v = what[0] == 'g' ? e.group : e.label;
        if (v != name) continue;
        if (count++ == 0) first_line = e.line;
      }
      if (count < min_clips) {
        return InvalidArgumentError(Where(source, first_line) + ": " + what + " '" + name +
                                    "' has " + std::to_string(count) + " clip(s), at least " +
                                    std::to_string(min_clips) + " needed");
      }
    }
  }
  return Status::Ok();
}

// The manifest as a whole: a header, clips, enough groups, enough clips per
// group and label, and at least two labels.
Status CheckWholeManifest(const Manifest& manifest, bool have_header, std::string_view source,
                          const ManifestRequirements& requirements) {
  if (!have_header) {
    return InvalidArgumentError(std::string(source) + ": empty manifest (no header line)");
  }
  if (manifest.entries.empty()) {
    return InvalidArgumentError(std::string(source) + ": no clips listed");
  }
  if (static_cast<int>(manifest.groups.size()) < requirements.min_groups) {
    return InvalidArgumentError(
        std::string(source) + ": " + std::to_string(manifest.groups.size()) +
        " group(s); leave-one-group-out needs at least " + std::to_string(requirements.min_groups));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckClipCounts(manifest, source, requirements));
  if (manifest.labels.size() < 2) {
    return InvalidArgumentError(std::string(source) +
                                ": only one label; regression needs at least 2");
  }
  return Status::Ok();
}

}  // namespace

// Line by line (blank lines and '#' comments skipped), then the checks that
// need the whole manifest.
Result<Manifest> ParseManifest(std::string_view text, std::string_view source,
                               const std::string& base_dir,
                               const ManifestRequirements& requirements) {
  Manifest manifest;
  manifest.source = std::string(source);
  manifest.text_hash = Fnv1a64(text);

  ManifestState state;
  int line_no = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view line = Trim(text.substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    CIRCUMPLEX_RETURN_IF_ERROR(
        ParseLine(line, line_no, source, base_dir, requirements, &state, &manifest));
  }
  CIRCUMPLEX_RETURN_IF_ERROR(CheckWholeManifest(manifest, state.have_header, source, requirements));
  return manifest;
}

Result<Manifest> LoadManifest(const std::string& path, const ManifestRequirements& requirements) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return NotFoundError(path + ": cannot read manifest: " + ec.message());
  if (size > kMaxManifestBytes) {
    return InvalidArgumentError(path + ": manifest larger than " +
                                std::to_string(kMaxManifestBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open manifest");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string base = std::filesystem::path(path).parent_path().string();
  CIRCUMPLEX_ASSIGN_OR_RETURN(Manifest manifest,
                              ParseManifest(text.str(), path, base, requirements));
  for (const ManifestEntry& e : manifest.entries) {
    if (!std::filesystem::is_regular_file(e.path, ec)) {
      return NotFoundError(Where(path, e.line) + ": no such file " + e.file + " (looked for " +
                           e.path + ")");
    }
  }
  return manifest;
}

}  // namespace circumplex
