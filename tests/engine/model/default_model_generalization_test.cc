// The committed model (models/default.bundle) on data it never saw: the
// figures that chose it (models/README.md), held as floors so that a
// retrained bundle that generalises worse fails here, whatever its
// leave-one-group-out figures.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model/bundle.h"
#include "engine/model/generalization.h"
#include "tests/support/test_data.h"

namespace circumplex {
namespace {

TEST(DefaultModelGeneralization, DevSetOrderingsTempoSweepContinuityAndCalibration) {
  if (!testing::HaveData()) GTEST_SKIP() << "no shared data at " << testing::DataDir();
  const Result<std::shared_ptr<const Model>> model =
      LoadBundle(testing::SourceDir() + "/models/default.bundle");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const Result<std::vector<std::string>> dev =
      ListBvhFiles(testing::DataDir() + "/bandai-namco-2-dev/bvh");
  ASSERT_TRUE(dev.ok()) << dev.status().ToString();
  std::vector<std::string> all;
  for (const char* folder : {"/bandai-namco-1/bvh", "/bandai-namco-2-dev/bvh", "/cmu-131"}) {
    const Result<std::vector<std::string>> files = ListBvhFiles(testing::DataDir() + folder);
    ASSERT_TRUE(files.ok()) << files.status().ToString();
    all.insert(all.end(), files->begin(), files->end());
  }
  const Result<GeneralizationReport> r =
      EvaluateGeneralization(**model, *dev, all, GeneralizationOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // Measured: arousal 18/18, valence 18/18, sweep 236/240, no window on a
  // label, noise median 0.014, dev `normal` at (+0.12, +0.12).
  EXPECT_EQ(r->dev.arousal.num_pairs, 18);
  EXPECT_GE(r->dev.arousal.accuracy(), 0.9);
  EXPECT_GE(r->dev.valence.accuracy(), 0.75);
  EXPECT_EQ(r->tempo.clips.size(), 240u);
  EXPECT_GE(r->tempo.num_strictly_increasing, 0.95 * 240);
  EXPECT_LT(r->dev.snapped_fraction(), 0.05);
  EXPECT_GT(r->dev.root_speed_spearman, 0.3);
  EXPECT_LT(r->perturbation.noise.median, 0.05);
  EXPECT_LT(r->perturbation.trim.max, 0.05);
  bool saw_normal = false;
  for (const StyleMean& s : r->dev.styles) {
    if (s.style != "normal") continue;
    saw_normal = true;
    EXPECT_LT(std::hypot(s.mean_point.valence, s.mean_point.arousal), 0.3);
  }
  EXPECT_TRUE(saw_normal);
}

}  // namespace
}  // namespace circumplex
