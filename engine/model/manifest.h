// Training manifest: which clips to learn from, and what emotion each shows.
//
// A manifest is a CSV file with a header naming the columns
// file,group,label,valence,arousal (any order, all five required, nothing
// else). `file` is a BVH path relative to the manifest's folder (absolute
// paths are accepted too); `group` is what leave-one-group-out holds out (the
// paper's performer; the Bandai-Namco manifest's motion content); `label` is
// the emotion word and (valence, arousal) its point in the unit disk. A label
// must carry the same point on every line, since the labels become the
// model's emotion centres. Blank lines and lines starting with '#' are
// skipped; fields are trimmed; quoting is not supported (no field needs a
// comma).
//
// Every error reads "<manifest>:<line>: <what is wrong>", so a person can go
// straight to the line. Parsing is separate from checking the files exist so
// the parser can be tested on text alone.
#ifndef CIRCUMPLEX_ENGINE_MODEL_MANIFEST_H_
#define CIRCUMPLEX_ENGINE_MODEL_MANIFEST_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.h"

namespace circumplex {

struct ManifestEntry {
  std::string file;  // as written in the manifest
  std::string path;  // resolved against the manifest's folder
  std::string group;
  std::string label;
  double valence = 0.0;  // [-1, 1], inside the unit disk with arousal
  double arousal = 0.0;  // [-1, 1]
  int line = 0;          // 1-based line in the manifest, for messages
};

struct ManifestRequirements {
  // Leave-one-group-out needs at least two groups; each group and label must
  // have enough clips for its mean to mean something.
  int min_groups = 2;
  int min_clips_per_group = 2;
  int min_clips_per_label = 2;
  int max_entries = 100'000;
};

struct Manifest {
  std::string source;                  // the name used in messages
  std::vector<ManifestEntry> entries;  // in file order
  // Distinct groups and labels in order of first appearance (deterministic).
  std::vector<std::string> groups;
  std::vector<std::string> labels;
  // FNV-1a-64 of the manifest text exactly as read.
  uint64_t text_hash = 0;

  // Index into groups / labels of an entry's group / label.
  int GroupIndex(const std::string& group) const;
  int LabelIndex(const std::string& label) const;
};

// Parses manifest text. `base_dir` resolves relative file paths ("" keeps
// them as written). Checks the header, field counts, numbers, the unit disk,
// duplicate files, label consistency and the requirements; not the files.
Result<Manifest> ParseManifest(std::string_view text, std::string_view source,
                               const std::string& base_dir,
                               const ManifestRequirements& requirements = {});

// Reads the manifest at `path`, parses it with base_dir = its folder, and
// checks every listed file exists ("<manifest>:<line>: no such file ...").
Result<Manifest> LoadManifest(const std::string& path,
                              const ManifestRequirements& requirements = {});

// 64-bit FNV-1a, for content hashes in the bundle (no dependency, stable).
uint64_t Fnv1a64(std::string_view bytes, uint64_t seed = 0xcbf29ce484222325ULL);
// "fnv1a64:" followed by 16 lower-case hex digits.
std::string FormatHash(uint64_t hash);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_MANIFEST_H_
