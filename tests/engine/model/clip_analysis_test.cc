#include "engine/model/clip_analysis.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "engine/model/bundle.h"
#include "engine/model/feature_attribution.h"
#include "engine/motion/bvh.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

Result<ClipFeatures> Extract(const Clip& clip, const PoseClusters* assign) {
  ClipExtractionOptions options;
  options.assign_clusters = assign;
  return ExtractClipFeatures(clip, options);
}

void ExpectSamePrediction(const ClipPrediction& a, const ClipPrediction& b) {
  EXPECT_EQ(a.point.valence, b.point.valence);
  EXPECT_EQ(a.point.arousal, b.point.arousal);
  EXPECT_EQ(a.occupancy, b.occupancy);
  ASSERT_EQ(a.windows.size(), b.windows.size());
  for (size_t w = 0; w < a.windows.size(); ++w) {
    EXPECT_EQ(a.windows[w].cluster, b.windows[w].cluster) << "window " << w;
    EXPECT_EQ(a.windows[w].point.valence, b.windows[w].point.valence) << "window " << w;
    EXPECT_EQ(a.windows[w].point.arousal, b.windows[w].point.arousal) << "window " << w;
  }
}

// Clusters assigned while the features are made keep a cluster per window
// instead of a pose, and every prediction is what the poses would give, to
// the bit, for each predictor (the CMU sample: 120 Hz, resampled).
TEST(ClipAnalysis, ClustersAssignedDuringExtractionPredictAsThePosesDo) {
  Result<std::shared_ptr<const Model>> loaded =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();

  const Result<ClipFeatures> posed = Extract(*clip, nullptr);
  ASSERT_TRUE(posed.ok()) << posed.status().ToString();
  const Result<ClipFeatures> assigned = Extract(*clip, &(*loaded)->clusters);
  ASSERT_TRUE(assigned.ok()) << assigned.status().ToString();
  const int windows = posed->windows.num_windows();
  ASSERT_GT(windows, 100);
  EXPECT_EQ(posed->assigned_by, nullptr);
  EXPECT_TRUE(posed->window_clusters.empty());
  EXPECT_EQ(assigned->assigned_by, &(*loaded)->clusters);
  EXPECT_TRUE(assigned->window_poses.empty()) << "the poses are not kept";
  ASSERT_EQ(assigned->window_clusters.size(), static_cast<size_t>(windows));
  EXPECT_TRUE(assigned->windows.values == posed->windows.values);
  for (int w = 0; w < windows; ++w) {
    ASSERT_EQ(assigned->window_clusters[w],
              AssignCluster((*loaded)->clusters, posed->window_poses[w]))
        << "window " << w;
    ASSERT_EQ(assigned->ClusterOf((*loaded)->clusters, w),
              posed->ClusterOf((*loaded)->clusters, w));
  }

  for (const Predictor predictor : {Predictor::kCueRidge, Predictor::kRbf, Predictor::kExemplars}) {
    SCOPED_TRACE(static_cast<int>(predictor));
    Model model = **loaded;
    model.options.predictor = predictor;
    // The copy's clusters are other clusters: its features must be its own.
    const Result<ClipFeatures> own = Extract(*clip, &model.clusters);
    ASSERT_TRUE(own.ok());
    ExpectSamePrediction(PredictClip(model, *own).value(), PredictClip(model, *posed).value());
    Result<FeatureProbe> from_clusters = FeatureProbe::Create(model, *own);
    ASSERT_TRUE(from_clusters.ok()) << from_clusters.status().ToString();
    Result<FeatureProbe> from_poses = FeatureProbe::Create(model, *posed);
    ASSERT_TRUE(from_poses.ok()) << from_poses.status().ToString();
    EXPECT_EQ(from_clusters->point().valence, from_poses->point().valence);
    EXPECT_EQ(from_clusters->point().arousal, from_poses->point().arousal);
    EXPECT_EQ(from_clusters->read_features(), from_poses->read_features());
  }
}

// Clusters assigned by another model's clusters are not taken for this
// one's: without poses to assign again, the probe and the prediction refuse
// the features.
TEST(ClipAnalysis, AProbeRefusesClustersAnotherModelAssigned) {
  Result<std::shared_ptr<const Model>> loaded =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_TRUE(clip.ok());
  Model other = **loaded;
  other.options.predictor = Predictor::kRbf;
  const Result<ClipFeatures> assigned = Extract(*clip, &(*loaded)->clusters);
  ASSERT_TRUE(assigned.ok());
  const Result<FeatureProbe> probe = FeatureProbe::Create(other, *assigned);
  ASSERT_FALSE(probe.ok());
  EXPECT_NE(probe.status().message().find("0 poses for"), std::string::npos)
      << probe.status().message();
  // Nor does the prediction take them (it would have no cluster to read),
  // and features made span by span have no matrix to predict from whole.
  const Result<ClipPrediction> prediction = PredictClip(other, *assigned);
  ASSERT_FALSE(prediction.ok());
  EXPECT_NE(prediction.status().message().find("window 0 has no cluster of this model"),
            std::string::npos)
      << prediction.status().message();
  ClipFeatures no_rows = *assigned;
  no_rows.windows.values = Eigen::MatrixXd();
  EXPECT_FALSE(PredictClip(**loaded, no_rows).ok());
  EXPECT_TRUE(PredictClip(**loaded, *assigned).ok());
}

// The window matrix made and predicted a span at a time: every row is the
// whole matrix's to the bit whatever the span; one span of every window
// predicts exactly as PredictClip does, and more spans give the same
// windows and a clip point and mean equal to rounding.
TEST(ClipAnalysis, SpansOfWindowsPredictAsTheWholeMatrixDoes) {
  Result<std::shared_ptr<const Model>> loaded =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const Model& model = **loaded;
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const Result<ClipFeatures> whole = Extract(*clip, &model.clusters);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  const Eigen::MatrixXd& values = whole->windows.values;
  const int windows = whole->windows.num_windows();
  const ClipPrediction expected = PredictClip(model, *whole).value();
  const Eigen::VectorXd expected_mean = values.colwise().mean().transpose();

  for (const int span : {windows, 1, 7, 64, 100000}) {
    SCOPED_TRACE("span " + std::to_string(span));
    ClipExtractionOptions options;
    options.assign_clusters = &model.clusters;
    options.span_windows = span;
    ClipPredictionBuilder builder(model);
    int next = 0;
    Result<ClipFeatures> spans = ExtractClipFeatureSpans(
        *clip, options, [&](const ClipFeatures& f, int first, const Eigen::MatrixXd& rows) {
          EXPECT_EQ(first, next) << "spans in window order";
          EXPECT_LE(rows.rows(), span);
          EXPECT_EQ(f.window_clusters.size(), static_cast<size_t>(windows));
          EXPECT_TRUE(rows == values.middleRows(first, rows.rows())) << "rows from " << first;
          next = first + static_cast<int>(rows.rows());
          return builder.Add(f, first, rows);
        });
    ASSERT_TRUE(spans.ok()) << spans.status().ToString();
    EXPECT_EQ(next, windows);
    EXPECT_EQ(spans->windows.values.size(), 0) << "no whole matrix";
    EXPECT_EQ(spans->windows.center_frames, whole->windows.center_frames);
    EXPECT_EQ(spans->window_clusters, whole->window_clusters);
    const ClipPrediction got = builder.Finish(*spans).value();
    if (span >= windows) {
      ExpectSamePrediction(got, expected);
      EXPECT_TRUE(builder.clip_mean() == expected_mean);
      EXPECT_EQ(got.novelty, expected.novelty);
    } else {
      EXPECT_EQ(got.occupancy, expected.occupancy);
      ASSERT_EQ(got.windows.size(), expected.windows.size());
      for (int w = 0; w < windows; ++w) {
        ASSERT_EQ(got.windows[w].point.valence, expected.windows[w].point.valence);
        ASSERT_EQ(got.windows[w].point.arousal, expected.windows[w].point.arousal);
        ASSERT_EQ(got.windows[w].cluster, expected.windows[w].cluster);
      }
      EXPECT_LT((builder.clip_mean() - expected_mean).cwiseAbs().maxCoeff(),
                1e-12 * (1.0 + expected_mean.cwiseAbs().maxCoeff()));
      EXPECT_NEAR(got.point.valence, expected.point.valence, 1e-12);
      EXPECT_NEAR(got.point.arousal, expected.point.arousal, 1e-12);
      EXPECT_NEAR(got.novelty, expected.novelty, 1e-9);
    }
    // The cue ridge's probe needs only the clip mean, not the matrix.
    Result<FeatureProbe> probe = FeatureProbe::Create(model, *spans, builder.clip_mean());
    ASSERT_TRUE(probe.ok()) << probe.status().ToString();
    EXPECT_NEAR(probe->point().valence, expected.point.valence, 1e-12);
  }

  // Windows every 3 frames (Analyze's window_stride) span by span too.
  {
    ClipExtractionOptions options;
    options.window_stride = 3;
    const Result<ClipFeatures> strided = ExtractClipFeatures(*clip, options);
    ASSERT_TRUE(strided.ok());
    options.span_windows = 5;
    Eigen::MatrixXd rows_seen(strided->windows.values.rows(), kNumDerivedFeatures);
    Result<ClipFeatures> spans = ExtractClipFeatureSpans(
        *clip, options, [&](const ClipFeatures&, int first, const Eigen::MatrixXd& rows) {
          rows_seen.middleRows(first, rows.rows()) = rows;
          return Status::Ok();
        });
    ASSERT_TRUE(spans.ok());
    EXPECT_EQ(spans->windows.center_frames, strided->windows.center_frames);
    EXPECT_TRUE(rows_seen == strided->windows.values);
  }

  // A model that reads every row still needs them, and says so; a sink's
  // error stops the extraction and comes back.
  Model rbf = model;
  rbf.options.predictor = Predictor::kRbf;
  ClipExtractionOptions options;
  options.assign_clusters = &model.clusters;
  options.span_windows = 16;
  int calls = 0;
  Result<ClipFeatures> stopped = ExtractClipFeatureSpans(
      *clip, options, [&](const ClipFeatures&, int, const Eigen::MatrixXd&) {
        return ++calls == 2 ? CancelledError("enough") : Status::Ok();
      });
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.status().message(), "enough");
  EXPECT_EQ(calls, 2);
  const Result<ClipFeatures> rbf_whole = Extract(*clip, &rbf.clusters);
  ASSERT_TRUE(rbf_whole.ok());
  const Result<FeatureProbe> rows = FeatureProbe::Create(rbf, *rbf_whole, expected_mean);
  EXPECT_TRUE(rows.ok()) << rows.status().ToString();
  ClipFeatures without = *rbf_whole;
  without.windows.values = Eigen::MatrixXd();
  EXPECT_FALSE(FeatureProbe::Create(rbf, without, expected_mean).ok());
  options.span_windows = 0;
  EXPECT_FALSE(
      ExtractClipFeatureSpans(*clip, options, [](const ClipFeatures&, int, const Eigen::MatrixXd&) {
        return Status::Ok();
      }).ok());
}

void ExpectSamePose(const PoseDescriptor& a, const PoseDescriptor& b, const std::string& what) {
  ASSERT_EQ(a.height, b.height) << what;
  for (int bone = 0; bone < kNumPoseBones; ++bone) {
    ASSERT_TRUE(a.bones[bone].coeffs() == b.bones[bone].coeffs()) << what << " bone " << bone;
  }
}

// A clip longer than one span is gone through by forward kinematics frame
// by frame, never holding its world positions or whole track: its body,
// window poses, sampled poses and rows are the whole extraction's to the
// bit, with or without clusters assigned, for window strides of 1 and 3.
TEST(ClipAnalysis, ALongClipSpanBySpanHasTheWholeExtractionsPosesAndBody) {
  Result<Clip> clip = LoadBvhClip(testing::SourceDir() + "/samples/131_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  for (const int stride : {1, 3}) {
    ClipExtractionOptions options;
    options.window_stride = stride;
    options.pose_stride = 7;
    const Result<ClipFeatures> whole = ExtractClipFeatures(*clip, options);
    ASSERT_TRUE(whole.ok()) << whole.status().ToString();
    const int windows = whole->windows.num_windows();
    for (const int span : {1, 9, windows - 1}) {
      SCOPED_TRACE("stride " + std::to_string(stride) + " span " + std::to_string(span));
      options.span_windows = span;
      Eigen::MatrixXd rows_seen(windows, kNumDerivedFeatures);
      Result<ClipFeatures> spans = ExtractClipFeatureSpans(
          *clip, options, [&](const ClipFeatures& f, int first, const Eigen::MatrixXd& rows) {
            EXPECT_EQ(f.window_poses.size(), static_cast<size_t>(windows)) << "poses first";
            rows_seen.middleRows(first, rows.rows()) = rows;
            return Status::Ok();
          });
      ASSERT_TRUE(spans.ok()) << spans.status().ToString();
      EXPECT_TRUE(rows_seen == whole->windows.values);
      const BodyMetrics& a = spans->body;
      const BodyMetrics& b = whole->body;
      EXPECT_EQ(a.up_axis, b.up_axis);
      EXPECT_EQ(a.up_sign, b.up_sign);
      EXPECT_EQ(a.unit_name, b.unit_name);
      EXPECT_EQ(a.height_units, b.height_units);
      EXPECT_EQ(a.floor_height_units, b.floor_height_units);
      EXPECT_EQ(spans->windows.center_frames, whole->windows.center_frames);
      ASSERT_EQ(spans->window_poses.size(), whole->window_poses.size());
      for (size_t w = 0; w < spans->window_poses.size(); ++w) {
        ExpectSamePose(spans->window_poses[w], whole->window_poses[w],
                       "window " + std::to_string(w));
      }
      ASSERT_EQ(spans->sampled_poses.size(), whole->sampled_poses.size());
      ASSERT_GT(spans->sampled_poses.size(), 10u);
      for (size_t k = 0; k < spans->sampled_poses.size(); ++k) {
        ExpectSamePose(spans->sampled_poses[k], whole->sampled_poses[k],
                       "sample " + std::to_string(k));
      }
    }
  }
}

}  // namespace
}  // namespace circumplex
