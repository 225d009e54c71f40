// The model bundle file: Model <-> proto/circumplex/v1/bundle.proto.
//
// Saving validates the model, serialises deterministically (no map fields;
// CodedOutputStream's deterministic mode for good measure) and writes
// atomically (a temporary file in the same folder, then rename), so a
// reader never sees half a bundle and the same model always gives the same
// bytes.
//
// Loading treats the file as hostile: it refuses files over kMaxBundleBytes
// before reading them, checks the magic and format_version before anything
// else, converts every array with its size checked against the sizes it
// must match (a matrix's values against rows x cols, a medoid's 44
// quaternion entries, ...), then runs ValidateModel for the cross-checks and
// values (finite, in range, unit quaternions). Any failure is a clear
// Status; nothing here aborts. The protobuf types stay inside bundle.cc, so
// the rest of the engine never sees them.
#ifndef CIRCUMPLEX_ENGINE_MODEL_BUNDLE_H_
#define CIRCUMPLEX_ENGINE_MODEL_BUNDLE_H_

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "engine/common/status.h"
#include "engine/model/model.h"

namespace circumplex {

// The layout version this engine writes and the only one it reads.
constexpr int kBundleFormatVersion = 1;
constexpr char kBundleMagic[] = "circumplex-model-bundle";
// Real bundles are well under 1 MB.
constexpr size_t kMaxBundleBytes = size_t{64} << 20;

// Validates and serialises a model.
Result<std::string> SerializeBundle(const Model& model);
// SerializeBundle written atomically to `path`.
Status SaveBundle(const Model& model, const std::string& path);

// Parses bundle bytes; `source` names them in messages ("<path>: ...").
Result<std::shared_ptr<const Model>> ParseBundle(std::string_view bytes, std::string_view source);
// Reads (size-checked) and parses a bundle file.
Result<std::shared_ptr<const Model>> LoadBundle(const std::string& path);
// Reads a bundle file's bytes, refusing files over kMaxBundleBytes.
Result<std::string> ReadBundleBytes(const std::string& path);

// The bundle's content in Protobuf's JSON mapping (field names as in the
// proto, lowerCamelCase), for `model-info --json`. Checks the bytes as
// ParseBundle does first, so hostile files are refused the same way.
Result<std::string> BundleToJson(std::string_view bytes, std::string_view source);

}  // namespace circumplex

#endif  // CIRCUMPLEX_ENGINE_MODEL_BUNDLE_H_
