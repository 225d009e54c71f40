#include "tests/support/test_data.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace circumplex::testing {

std::string DataDir() {
  const char* env = std::getenv("CIRCUMPLEX_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return CIRCUMPLEX_DEFAULT_DATA_DIR;
}

bool HaveData() {
  std::error_code ec;
  return std::filesystem::is_directory(DataDir() + "/bandai-namco-1", ec);
}

std::string SourceDir() { return CIRCUMPLEX_SOURCE_DIR; }
std::string SampleClip() { return SourceDir() + "/samples/131_01.bvh"; }

std::string BinaryDir() { return CIRCUMPLEX_BINARY_DIR; }

std::vector<std::string> ListBvh(const std::string& sub) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(DataDir() + "/" + sub, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".bvh") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << "cannot read " << path;
    return {};
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace circumplex::testing
