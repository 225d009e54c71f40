// The preview page's data and the page itself, shared by the two commands
// that write it: `circumplex-offline preview IN OUT -o PAGE` (the engine
// analyses both clips) and `circumplex stylize ... --preview PAGE` (the
// server's replies say where each clip is). Each command fills a
// PreviewData from what it has; this library turns it into the page's JSON,
// puts that into the page template (preview_page.h) and writes the file.
// What the page does with the data: client/preview/README.md.
//
// A binary built without npm and node has no page (client/CMakeLists.txt):
// PageBuiltIn() is false and RenderPreviewPage fails with PageUnavailable's
// message, so both commands say the same thing.
#ifndef CIRCUMPLEX_CLIENT_PREVIEW_PREVIEW_WRITER_H_
#define CIRCUMPLEX_CLIENT_PREVIEW_PREVIEW_WRITER_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/common/status.h"
#include "engine/model/emotion_space.h"
#include "engine/motion/clip.h"

namespace circumplex::preview {

// A point of a timeline or of a curve: seconds from the clip's start and
// where the clip is (or was asked to be) then.
struct TimedPoint {
  double time_s = 0.0;
  AffectPoint point;
};

// One of the page's two clips.
struct PreviewClip {
  std::string file;      // as the page names it
  std::string bvh_text;  // what the page plays
  double duration_s = 0.0;
  AffectPoint point;  // the clip's analysed point
  std::string word;   // its nearest word (or "neutral")
  // The file's up axis (BodyMetrics): the page turns it to +Y.
  int up_axis = 1;
  double up_sign = 1.0;
  std::vector<TimedPoint> timeline;  // per window, the window's centre time
};

struct PreviewData {
  std::string generator;  // the tool and its version
  // Where the analyses came from, e.g. {"bundle", path} or {"server", address},
  // written into the page's data in this order.
  std::vector<std::pair<std::string, std::string>> source;
  PreviewClip input;
  PreviewClip output;
  // An edit towards an emotion curve: the keys asked for, in the output's
  // seconds; empty otherwise.
  std::vector<TimedPoint> asked_curve;
};

// Whether this binary carries the page.
bool PageBuiltIn();
// "three 0.187.0 (MIT)": the three.js the page carries ("" without a page).
const char* PageThreeVersion();
// Why there is no page, naming `tool` (e.g. "circumplex-offline") and how
// to get one; FailedPrecondition.
Status PageUnavailable(std::string_view tool);

// The file's up axis as the engine's analysis finds it (MapHumanoid,
// MeasureBody over the clip's frames), into out->up_axis and up_sign.
Status MeasureUpAxis(const Clip& clip, PreviewClip* out);

// The whole page: the template with `data` filled in. Deterministic.
// PageUnavailable("this binary") without a page.
Result<std::string> RenderPreviewPage(const PreviewData& data);

// `page` to `path` ("-": stdout); a file is written beside it first and
// renamed, so a failed run leaves no half page. Errors name the path.
Status WritePreviewPage(const std::string& path, const std::string& page);

}  // namespace circumplex::preview

#endif  // CIRCUMPLEX_CLIENT_PREVIEW_PREVIEW_WRITER_H_
