#include "client/cli/stylize_preview.h"

#include <vector>

#include "circumplex/build_info.h"
#include "client/preview/preview_writer.h"
#include "wire/clip_codec.h"

namespace circumplex::cli {
namespace {

AffectPoint FromProto(const pb::AffectPoint& p) { return {p.valence(), p.arousal()}; }

std::vector<preview::TimedPoint> Timeline(
    const google::protobuf::RepeatedPtrField<pb::WindowEmotion>& windows) {
  std::vector<preview::TimedPoint> out;
  out.reserve(windows.size());
  for (const pb::WindowEmotion& w : windows) out.push_back({w.time_s(), FromProto(w.point())});
  return out;
}

// A clip's BVH text, duration and up axis; the caller adds where it sits.
// The overrides are the upload's (--override), so the up axis is measured
// on the body the server analysed.
Result<preview::PreviewClip> PageClip(const RawBvh& raw, const std::string& name,
                                      const pb::ClipHeader& header) {
  preview::PreviewClip c;
  c.file = name;
  c.bvh_text = FormatBvh(raw);
  c.duration_s = raw.num_frames > 1 ? (raw.num_frames - 1) * raw.frame_time_s : 0.0;
  Result<Clip> clip = BuildClip(raw);
  if (!clip.ok()) return clip.status().WithContext(name);
  Result<HumanoidOverrides> overrides =
      server::OverridesFromProto(header.humanoid_overrides(), clip->skeleton(), "--override");
  if (!overrides.ok()) return overrides.status().WithContext(name);
  clip->set_humanoid_overrides(std::move(overrides).value());
  const Status up = preview::MeasureUpAxis(*clip, &c);
  if (!up.ok()) return up.WithContext(name);
  return c;
}

}  // namespace

Result<size_t> WriteStylizePreview(const std::string& path, const StylizePreviewInputs& in) {
  const pb::StylizeSummary& summary = *in.summary;
  preview::PreviewData data;
  data.generator = std::string("circumplex ") + CIRCUMPLEX_VERSION_STRING;
  data.source = {{"server", in.server}};
  CIRCUMPLEX_ASSIGN_OR_RETURN(data.input, PageClip(in.input->raw, in.input_name, in.input->header));
  data.input.point = FromProto(in.input_report->point());
  data.input.word = in.input_report->nearest_word();
  data.input.timeline = Timeline(in.input_report->timeline());
  CIRCUMPLEX_ASSIGN_OR_RETURN(data.output, PageClip(*in.output, in.output_name, in.input->header));
  data.output.point = FromProto(summary.achieved());
  data.output.word = summary.achieved_word();
  data.output.timeline = Timeline(summary.achieved_timeline());
  for (const pb::EmotionCurveKey& k : summary.asked_curve()) {
    // The summary gives the keys as points; one without has no place.
    if (k.has_point()) data.asked_curve.push_back({k.time_s(), FromProto(k.point())});
  }
  CIRCUMPLEX_ASSIGN_OR_RETURN(const std::string page, preview::RenderPreviewPage(data));
  CIRCUMPLEX_RETURN_IF_ERROR(preview::WritePreviewPage(path, page));
  return page.size();
}

}  // namespace circumplex::cli
