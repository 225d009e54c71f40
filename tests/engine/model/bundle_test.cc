#include "engine/model/bundle.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "circumplex/v1/bundle.pb.h"
#include "tests/engine/model/tiny_model.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

namespace pb = ::circumplex::v1;

std::string TinyBytes() {
  auto bytes = SerializeBundle(testing::TinyModel());
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  return bytes.ok() ? *bytes : std::string();
}

pb::ModelBundle TinyProto() {
  pb::ModelBundle b;
  EXPECT_TRUE(b.ParseFromString(TinyBytes()));
  return b;
}

// Error message of parsing a modified bundle ("" when it loads).
template <typename Edit>
std::string ErrorAfter(Edit edit) {
  pb::ModelBundle b = TinyProto();
  edit(&b);
  auto m = ParseBundle(b.SerializeAsString(), "m.bundle");
  return m.ok() ? "" : m.status().message();
}

TEST(BundleValidity, RefusesDamagedOrHostileBundles) {
  EXPECT_EQ(ParseBundle("", "m.bundle").status().message(),
            "m.bundle: empty file, not a model bundle");
  EXPECT_EQ(ParseBundle("BVH HIERARCHY\n", "m.bundle").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->set_magic("other"); }),
            "m.bundle: not a model bundle (magic tag missing)");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->set_format_version(2); }),
            "m.bundle: unsupported bundle format version 2 (this engine reads version 1)");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->clear_format_version(); }),
            "m.bundle: unsupported bundle format version 0 (this engine reads version 1)");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->set_feature_schema_version(kFeatureSchemaVersion + 1);
            }),
            "m.bundle: bundle uses feature schema version " +
                std::to_string(kFeatureSchemaVersion + 1) + ", this engine computes version " +
                std::to_string(kFeatureSchemaVersion) + " (retrain the model)");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->mutable_feature_names()->SwapElements(0, 1); }),
            std::string("m.bundle: feature 0 is '") + FeatureSchema()[1].name +
                "' in the model but '" + FeatureSchema()[0].name + "' in this engine");
  // Array sizes that do not match what they must match.
  FeatureNormalization short_min;
  short_min.min = Eigen::VectorXd::Zero(120);
  short_min.max = Eigen::VectorXd::Ones(121);
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_normalization()->mutable_min()->RemoveLast();
            }),
            "m.bundle: normalization: " + short_min.Validate().message());
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_cluster_models(0)->mutable_regression()->mutable_linear()->set_rows(4);
            }),
            "m.bundle: cluster 0: regression linear weights: matrix of 4 x 2 holds 6 values");
  EXPECT_EQ(
      ErrorAfter([](pb::ModelBundle* b) {
        b->mutable_cluster_models(0)->mutable_regression()->mutable_linear()->set_rows(0xffffffffu);
      }),
      "m.bundle: cluster 0: regression linear weights: matrix of 4294967295 x 2 holds 6 "
      "values");
  EXPECT_EQ(
      ErrorAfter([](pb::ModelBundle* b) {
        b->mutable_pose_clusters()->mutable_medoids(1)->mutable_bone_rotations()->RemoveLast();
      }),
      "m.bundle: pose cluster 1: pose has 43 rotation values, expected 44");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->mutable_pose_clusters()->add_sizes(3); }),
            "m.bundle: pose clusters: 2 medoids but 3 sizes");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->mutable_cluster_models()->RemoveLast(); }),
            "m.bundle: 1 cluster models for 2 pose clusters");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_cluster_models(0)->set_selected_features(1, 300);
            }),
            "m.bundle: cluster 0: selected feature 300 out of range");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_cluster_models(0)->set_selected_features(1, 0);
            }),
            "m.bundle: cluster 0: selected features not strictly increasing");
  EXPECT_EQ(
      ErrorAfter([](pb::ModelBundle* b) { b->mutable_global_model()->set_uses_global(true); }),
      "m.bundle: global model: cannot defer to itself");
  EXPECT_NE(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_global_model()->mutable_exemplar_points()->set_rows(1);
            }),
            "");
  // Values: NaN weights, a non-unit quaternion, a point outside the disk.
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_global_model()->mutable_regression()->mutable_linear()->set_values(
                  0, std::numeric_limits<double>::quiet_NaN());
            }),
            "m.bundle: global model: regression: rbf regression: non-finite weight");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_pose_clusters()->mutable_medoids(0)->set_bone_rotations(3, 2.0);
            }),
            "m.bundle: pose cluster 0: pose: bone spine is not a unit quaternion");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->mutable_emotions(1)->set_valence(1.5); }),
            "m.bundle: emotion 'sad': point outside the unit disk");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) {
              b->mutable_global_model()->set_exemplar_bandwidth(-1.0);
            }),
            "m.bundle: global model: exemplar bandwidth must be finite and >= 0");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->mutable_training_options()->set_predictor(7); }),
            "m.bundle: unknown predictor 7");
  EXPECT_EQ(ErrorAfter([](pb::ModelBundle* b) { b->mutable_emotions(1)->set_label("happy"); }),
            "m.bundle: emotion 'happy': empty or repeated label");
}

TEST(BundleValidity, RefusesEveryTruncation) {
  const std::string bytes = TinyBytes();
  ASSERT_GT(bytes.size(), 1000u);
  // Dropping any suffix loses required data (the evaluation is last, and
  // even a cut inside it leaves a half-written field or wrong sizes).
  for (size_t n = 0; n < bytes.size(); n += 7) {
    auto m = ParseBundle(std::string_view(bytes).substr(0, n), "cut");
    EXPECT_FALSE(m.ok()) << "a bundle cut to " << n << " of " << bytes.size() << " bytes loaded";
  }
}

TEST(BundleValidity, FlippedBytesAreRefusedOrHarmless) {
  const std::string bytes = TinyBytes();
  int refused = 0;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    std::string damaged = bytes;
    damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
    auto m = ParseBundle(damaged, "flipped");
    if (!m.ok()) {
      ++refused;
      EXPECT_FALSE(m.status().message().empty());
      continue;
    }
    // What loads is a valid model (a changed double, say) and saves again.
    EXPECT_TRUE(ValidateModel(**m).ok());
    EXPECT_TRUE(SerializeBundle(**m).ok());
  }
  EXPECT_GT(refused, 0);
  // The magic tag's bytes are always checked.
  std::string no_magic = bytes;
  no_magic[5] = 'X';
  EXPECT_FALSE(ParseBundle(no_magic, "m").ok());
}

TEST(BundleValidity, RefusesOversizedInputBeforeParsing) {
  const std::string huge(kMaxBundleBytes + 1, '\0');
  auto m = ParseBundle(huge, "big.bundle");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(LoadBundle("/nonexistent/m.bundle").ok());
  EXPECT_EQ(LoadBundle("/nonexistent/m.bundle").status().code(), StatusCode::kNotFound);
}

TEST(BundleValidity, RefusesToSaveAnInvalidModel) {
  Model model = testing::TinyModel();
  model.global.regression.sigma = 0.0;
  auto bytes = SerializeBundle(model);
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.status().message(),
            "refusing to save model: global model: regression: rbf regression: sigma must be "
            "positive and finite");
}

TEST(BundleTest, StartsWithTheMagicTag) {
  const std::string bytes = TinyBytes();
  EXPECT_EQ(bytes.substr(0, 2), std::string("\x0a\x17", 2));
  EXPECT_EQ(bytes.substr(2, 23), kBundleMagic);
}

TEST(BundleTest, RoundTripIsByteIdenticalAndKeepsEveryField) {
  const Model original = testing::TinyModel();
  const std::string bytes = TinyBytes();
  auto loaded = ParseBundle(bytes, "tiny");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const Model& m = **loaded;
  auto again = SerializeBundle(m);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, bytes);

  EXPECT_EQ(m.feature_names, original.feature_names);
  EXPECT_EQ(m.normalization.max, original.normalization.max);
  ASSERT_EQ(m.clusters.num_clusters(), 2);
  EXPECT_EQ(m.clusters.sizes, original.clusters.sizes);
  EXPECT_QUAT_NEAR(m.clusters.medoids[1].bones[7], original.clusters.medoids[1].bones[7], 0);
  EXPECT_EQ(m.clusters.medoids[1].height, 0.3);
  EXPECT_EQ(m.cluster_models[0].selection.selected, (std::vector<int>{0, 5, 7}));
  EXPECT_TRUE(m.cluster_models[0].selection.used_fallback);
  EXPECT_EQ(m.cluster_models[0].selection.rows[5].reason, SelectionReason::kFallback);
  EXPECT_TRUE(m.cluster_models[1].uses_global);
  EXPECT_EQ(m.cluster_models[1].training_windows, 3);
  EXPECT_EQ(m.global.regression.linear, original.global.regression.linear);
  EXPECT_EQ(m.global.regression.bias, original.global.regression.bias);
  EXPECT_EQ(m.global.exemplar_points, original.global.exemplar_points);
  EXPECT_EQ(m.global.exemplar_bandwidth, 0.1);
  ASSERT_EQ(m.emotions.size(), 2u);
  EXPECT_EQ(m.emotions[1].label, "sad");
  EXPECT_EQ(m.emotions[1].point.arousal, -0.4);
  EXPECT_EQ(m.emotions[1].cluster_windows, (std::vector<int>{18, 2}));
  EXPECT_EQ(m.options.clustering.num_clusters, 2);
  EXPECT_EQ(m.options.predictor, original.options.predictor);
  EXPECT_EQ(m.training_data.groups, original.training_data.groups);
  ASSERT_TRUE(m.evaluation.has_value());
  EXPECT_EQ(m.evaluation->labels[0].mean_distance, 0.41);
  EXPECT_EQ(m.evaluation->clips[0].file, "a.bvh");
}

TEST(BundleTest, SaveIsAtomicAndLoadReadsItBack) {
  const auto dir = std::filesystem::temp_directory_path() / "circumplex_bundle_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "tiny.bundle").string();
  ASSERT_TRUE(SaveBundle(testing::TinyModel(), path).ok());
  // Only the bundle itself is left: no temporary file.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  auto m = LoadBundle(path);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ((*m)->emotions[0].label, "happy");
  EXPECT_FALSE(SaveBundle(testing::TinyModel(), (dir / "no/such/dir/x.bundle").string()).ok());
  std::filesystem::remove_all(dir);
}

TEST(BundleTest, JsonMappingShowsTheFields) {
  auto json = BundleToJson(TinyBytes(), "tiny");
  ASSERT_TRUE(json.ok()) << json.status().ToString();
  EXPECT_NE(json->find("\"formatVersion\": 1"), std::string::npos);
  EXPECT_NE(json->find("\"label\": \"sad\""), std::string::npos);
  EXPECT_FALSE(BundleToJson("garbage", "g").ok());
}

TEST(BundleTest, ExemplarPredictorIsSoftNearest) {
  const ClusterModel m = testing::TinyClusterModel({0, 1});
  Eigen::VectorXd near_happy(2);
  near_happy << 0.25, 0.0;
  const AffectPoint p = m.PredictFromExemplars(near_happy);
  // d^2 = 0.0025 vs 0.3025; h = 0.1 gives weights 1 : exp(-15).
  EXPECT_NEAR(p.valence, 0.9, 1e-5);
  EXPECT_NEAR(p.arousal, 0.1, 1e-5);
  ClusterModel hard = m;
  hard.exemplar_bandwidth = 0.0;
  Eigen::VectorXd middle = Eigen::VectorXd::Zero(2);
  // Equidistant: the hard rule takes the first.
  EXPECT_EQ(hard.PredictFromExemplars(middle).valence, 0.9);
  const AffectPoint soft = m.PredictFromExemplars(middle);
  EXPECT_NEAR(soft.valence, 0.05, 1e-12);
  EXPECT_NEAR(soft.arousal, -0.15, 1e-12);
}

TEST(BundleTest, CommittedDefaultBundleLoads) {
  const std::string path = testing::SourceDir() + "/models/default.bundle";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  auto m = LoadBundle(path);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ((*m)->emotions.size(), 8u);
  EXPECT_LT(std::filesystem::file_size(path), size_t{1} << 20);
}

}  // namespace
}  // namespace circumplex
