#include "client/preview/preview_writer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "client/common/bvh_stdio.h"
#include "client/preview/preview_page.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/humanoid.h"

namespace circumplex::preview {
namespace {

// Rounded to 1e-4, so the page's JSON stays short.
double Round4(double v) { return std::round(v * 1e4) / 1e4; }

// [time_s, valence, arousal] per point: the page's shape for timelines and
// curves.
nlohmann::ordered_json TimedPointsJson(const std::vector<TimedPoint>& points) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const TimedPoint& p : points) {
    out.push_back({Round4(p.time_s), Round4(p.point.valence), Round4(p.point.arousal)});
  }
  return out;
}

nlohmann::ordered_json ClipJson(const char* role, const PreviewClip& c) {
  nlohmann::ordered_json j;
  j["role"] = role;
  j["file"] = c.file;
  j["duration_s"] = c.duration_s;
  j["point"] = {{"valence", Round4(c.point.valence)}, {"arousal", Round4(c.point.arousal)}};
  j["word"] = c.word;
  j["up_axis"] = c.up_axis;
  j["up_sign"] = c.up_sign;
  j["timeline"] = TimedPointsJson(c.timeline);
  j["bvh"] = c.bvh_text;
  return j;
}

// The page's data: inside <script>, so no '<' (JSON allows \u003c in strings,
// the only place one can be).
std::string PageDataJson(const PreviewData& data) {
  nlohmann::ordered_json j;
  j["generator"] = data.generator;
  for (const auto& [key, value] : data.source) j[key] = value;
  nlohmann::ordered_json words = nlohmann::ordered_json::array();
  for (const EmotionWord& w : EmotionWords()) {
    const AffectPoint p = WordPoint(w);
    words.push_back(
        {{"name", w.name}, {"valence", Round4(p.valence)}, {"arousal", Round4(p.arousal)}});
  }
  j["words"] = std::move(words);
  j["clips"] = {ClipJson("input", data.input), ClipJson("output", data.output)};
  if (!data.asked_curve.empty()) j["asked_curve"] = TimedPointsJson(data.asked_curve);
  const std::string text =
      j.dump(-1, ' ', /*ensure_ascii=*/false, nlohmann::ordered_json::error_handler_t::replace);
  std::string safe;
  safe.reserve(text.size());
  for (const char ch : text) {
    if (ch == '<') {
      safe += "\\u003c";
    } else {
      safe += ch;
    }
  }
  return safe;
}

// The page template, or "" without the page (preview_page.h's functions
// are defined only when it was built).
std::string TemplateOrEmpty() {
#ifdef CIRCUMPLEX_HAVE_PREVIEW_PAGE
  return PageTemplate();
#else
  return "";
#endif
}

}  // namespace

bool PageBuiltIn() {
#ifdef CIRCUMPLEX_HAVE_PREVIEW_PAGE
  return true;
#else
  return false;
#endif
}

const char* PageThreeVersion() {
#ifdef CIRCUMPLEX_HAVE_PREVIEW_PAGE
  return ThreeVersion();
#else
  return "";
#endif
}

Status PageUnavailable(std::string_view tool) {
  return FailedPreconditionError(
      std::string(tool) +
      " was built without the preview page: npm and node were not found when it was configured "
      "(scripts/setup-deps installs them), or CIRCUMPLEX_PREVIEW_PAGE was OFF; reconfigure and "
      "rebuild");
}

Status MeasureUpAxis(const Clip& clip, PreviewClip* out) {
  CIRCUMPLEX_ASSIGN_OR_RETURN(const HumanoidMap map, MapHumanoid(clip.skeleton()));
  const std::vector<Eigen::Vector3d> world = WorldPositions(clip);
  CIRCUMPLEX_ASSIGN_OR_RETURN(const BodyMetrics body, MeasureBody(clip, map, world));
  out->up_axis = body.up_axis;
  out->up_sign = body.up_sign;
  return Status::Ok();
}

Result<std::string> RenderPreviewPage(const PreviewData& data) {
  std::string page = TemplateOrEmpty();
  if (page.empty()) return PageUnavailable("this binary");
  const size_t at = page.find(kDataPlaceholder);
  if (at == std::string::npos) return InternalError("the preview page template has no data slot");
  page.replace(at, kDataPlaceholder.size(), PageDataJson(data));
  return page;
}

Status WritePreviewPage(const std::string& path, const std::string& page) {
  if (client::IsStdio(path)) {
    std::fwrite(page.data(), 1, page.size(), stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      return DataLossError("cannot write the page to <stdout>");
    }
    return Status::Ok();
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return FailedPreconditionError("cannot write " + path + ": cannot create " + tmp);
    out.write(page.data(), static_cast<std::streamsize>(page.size()));
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      return DataLossError("cannot write " + path);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return FailedPreconditionError("cannot write " + path + ": " + ec.message());
  }
  return Status::Ok();
}

}  // namespace circumplex::preview
