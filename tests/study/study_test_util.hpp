#pragma once
// What the study's unit tests share: the source tree, and a fresh folder per test under the build's
// test-runs/study/.
#include <filesystem>
#include <string>

namespace dcalnet::study_test {

inline const std::filesystem::path kSrc = DCALNET_SOURCE_DIR;

inline std::filesystem::path fresh(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(DCALNET_TEST_RUNS_DIR) / "study" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace dcalnet::study_test
