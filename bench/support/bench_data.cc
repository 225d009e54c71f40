#include "bench/support/bench_data.h"

#include <cstdlib>
#include <utility>
#include <vector>

namespace circumplex::bench {

std::string DataDir() {
  const char* env = std::getenv("CIRCUMPLEX_DATA_DIR");
  return env && *env ? env : CIRCUMPLEX_DEFAULT_DATA_DIR;
}

Clip Tiled(const Clip& clip, int frames) {
  const size_t joints = static_cast<size_t>(clip.num_joints());
  const size_t translated = static_cast<size_t>(clip.skeleton().num_translated_joints());
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;
  for (int f = 0; f < frames; ++f) {
    const size_t src = static_cast<size_t>(f % clip.num_frames());
    rotations.insert(rotations.end(), clip.local_rotations().begin() + src * joints,
                     clip.local_rotations().begin() + (src + 1) * joints);
    translations.insert(translations.end(), clip.translations().begin() + src * translated,
                        clip.translations().begin() + (src + 1) * translated);
  }
  return std::move(Clip::Create(clip.skeleton(), clip.frame_time_s(), frames, std::move(rotations),
                                std::move(translations)))
      .value();
}

}  // namespace circumplex::bench
