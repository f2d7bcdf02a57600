#pragma once
// Shared helpers of the DDS tests (label `dds`).
//
// Isolation: every test uses its own DDS domain id (100..199, listed per test file) so tests can
// run in parallel without discovering each other, and topic names carry the test process's PID
// so that two users' runs on one machine never exchange samples.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "dds/participant.hpp"

namespace dcalnet::dds {
// Readable test parameters in gtest/ctest output (found by ADL).
inline void PrintTo(Backend b, std::ostream* os) { *os << to_string(b); }
}  // namespace dcalnet::dds

namespace dcalnet::test {

inline const std::filesystem::path kSourceDir = DCALNET_SOURCE_DIR;
inline const std::filesystem::path kSystemQos = kSourceDir / "deploy/qos/dcalnet.yaml";
inline const std::filesystem::path kTestQos = kSourceDir / "tests/dds/test_qos.yaml";
inline const std::string kProbe = DCALNET_DDS_PROBE;

inline bool backend_built(dds::Backend b) { return b == dds::Backend::Cyclone || DCALNET_HAVE_FASTDDS; }

/// Every driver the per-driver suites run against (a new driver: one more entry).
inline const std::vector<dds::Backend> kDrivers{dds::Backend::Cyclone, dds::Backend::FastDds};
inline int driver_index(dds::Backend b) {
  for (std::size_t i = 0; i < kDrivers.size(); ++i)
    if (kDrivers[i] == b) return static_cast<int>(i);
  return -1;
}
inline std::string driver_name(const ::testing::TestParamInfo<dds::Backend>& i) {
  return std::string(dds::to_string(i.param));
}

/// Skips the current test (with a message saying why) if a backend it needs is not built.
#define DCALNET_SKIP_UNLESS_BUILT(b)                                                          \
  do {                                                                                        \
    if (!::dcalnet::test::backend_built(b))                                                   \
      GTEST_SKIP() << "Fast DDS backend not built (common/dds/backends/fastdds/ missing or "   \
                      "DCALNET_DDS_FASTDDS=OFF)";                                             \
  } while (0)

inline std::string unique_topic(const std::string& what) {
  return "dcalnet_test_" + std::to_string(::getpid()) + "_" + what;
}

/// A fresh directory for a test's child logs, removed by the caller on success.
inline std::filesystem::path log_dir(const std::string& what) {
  auto d = std::filesystem::temp_directory_path() / ("dcalnet_dds_" + std::to_string(::getpid()) + "_" + what);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace dcalnet::test
