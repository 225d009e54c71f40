// Fuzzes ParseBundle, the code that reads model bundle bytes (a bundle may
// come from anywhere a user points --model). Beyond "no crash, no leak, no
// UB" it checks what validation promises: a bundle that loads can be used
// without further checks (every cluster model predicts, every pose is
// assigned a cluster) and saves again, and saving is a fixed point
// (serialise -> parse -> serialise gives the same bytes).
//
// Seeds: fuzz/corpus/bundle_loader/ holds a tiny valid bundle (the model of
// tests/engine/model/tiny_model.h) and a few damaged ones.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/features/features.h"
#include "engine/model/bundle.h"
#include "engine/model/pose_clusters.h"

namespace {

// Abort so libFuzzer records the input.
void Check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto model = circumplex::ParseBundle(bytes, "<fuzz>");
  if (!model.ok()) {
    Check(!model.status().message().empty());
    return 0;
  }
  const circumplex::Model& m = **model;
  const Eigen::VectorXd features = Eigen::VectorXd::Constant(circumplex::kNumDerivedFeatures, 0.5);
  for (int c = 0; c < m.clusters.num_clusters(); ++c) {
    for (const auto predictor : {circumplex::Predictor::kRbf, circumplex::Predictor::kExemplars}) {
      const circumplex::AffectPoint p = m.ModelForCluster(c).Predict(features, predictor);
      Check(circumplex::Radius(p) <= 1.0 + 1e-9);
    }
  }
  const int cluster = circumplex::AssignCluster(m.clusters, circumplex::PoseDescriptor{});
  Check(cluster >= 0 && cluster < m.clusters.num_clusters());
  auto saved = circumplex::SerializeBundle(m);
  Check(saved.ok());
  auto again = circumplex::ParseBundle(*saved, "<fuzz resaved>");
  Check(again.ok());
  auto saved_again = circumplex::SerializeBundle(**again);
  Check(saved_again.ok() && *saved_again == *saved);
  return 0;
}
