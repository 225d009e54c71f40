// `circumplex stylize --preview PAGE.html`: the page `circumplex-offline
// preview` writes (client/preview/preview_writer.h), made from what the
// server returned instead of a local analysis.
//
// Where each part comes from: the input's BVH is the upload's clip and its
// timeline the input's AnalyzeEmotion reply (the call --plot makes too: one
// upload and an analysis, cheap beside the edit; the Stylize summary has
// only the input's point); the output's BVH is the edited clip as written
// and its timeline the summary's achieved_timeline (the server's analysis of
// the output, a window every third of a second, the one that gave the
// achieved point, so the output is not sent back to be analysed); a curve's
// keys are the summary's asked_curve (output seconds). Each clip's up axis
// is measured here from its frames, as the engine's analysis measures it.
#ifndef CIRCUMPLEX_CLIENT_CLI_STYLIZE_PREVIEW_H_
#define CIRCUMPLEX_CLIENT_CLI_STYLIZE_PREVIEW_H_

#include <string>

#include "circumplex/v1/stylizer.pb.h"
#include "client/cli/clip_upload.h"
#include "engine/common/status.h"
#include "engine/motion/bvh.h"

namespace circumplex::cli {

namespace pb = ::circumplex::v1;

struct StylizePreviewInputs {
  const ClipUpload* input = nullptr;
  std::string input_name;  // as the page names the clips
  const pb::AnalyzeEmotionResponse* input_report = nullptr;
  const RawBvh* output = nullptr;
  std::string output_name;
  const pb::StylizeSummary* summary = nullptr;
  std::string server;  // the --server address, recorded in the page's data
};

// Writes the page to `path`; returns its size in bytes. Errors name the
// clip or the path.
Result<size_t> WriteStylizePreview(const std::string& path, const StylizePreviewInputs& in);

}  // namespace circumplex::cli

#endif  // CIRCUMPLEX_CLIENT_CLI_STYLIZE_PREVIEW_H_
