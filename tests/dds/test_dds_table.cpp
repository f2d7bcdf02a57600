// A 60 000-row DCAL table (case iii: 60 s at 1 kHz, n = 2, r = 3), written in 120 chunks of 500
// rows by a publisher process BEFORE any reader exists, reaches a reader process started later,
// complete, bit-identical and in order — with the system's own "table" QoS profile, per vendor and
// across vendors. Domain ids 164..167.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "dds_test_util.hpp"

namespace dds = dcalnet::dds;
using dcalnet::test::ChildProcess;
using namespace std::chrono_literals;

namespace {

struct Case {
  dds::Backend pub, sub;
  int domain;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << dds::to_string(c.pub) << "->" << dds::to_string(c.sub) << " domain " << c.domain;
}

std::string name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(dds::to_string(info.param.pub)) + "_to_" + std::string(dds::to_string(info.param.sub));
}

class LateJoinerTable : public ::testing::TestWithParam<Case> {};

TEST_P(LateJoinerTable, ArrivesCompleteAndInOrder) {
  const Case& c = GetParam();
  DCALNET_SKIP_UNLESS_BUILT(c.pub);
  DCALNET_SKIP_UNLESS_BUILT(c.sub);
  const std::string tag = "table_" + name({c, 0});
  const auto dir = dcalnet::test::log_dir(tag);
  const auto ready = dir / "written";
  auto args = [&](const char* role, dds::Backend b) {
    std::vector<std::string> a{dcalnet::test::kProbe, role, "--backend", std::string(dds::to_string(b)),
                               "--type", "TableChunkMsg", "--domain", std::to_string(c.domain),
                               "--topic", dcalnet::test::unique_topic(tag), "--qos",
                               dcalnet::test::kSystemQos.string(), "--profile", "table",
                               "--table-rows", "60000", "--rows-per-chunk", "500", "--n", "2",
                               "--r", "3", "--timeout-ms", "60000"};
    if (std::string(role) == "pub")
      a.insert(a.end(), {"--ready-file", ready.string(), "--stop-file", (dir / "stop").string()});
    else a.insert(a.end(), {"--mode", "listen"});
    return a;
  };
  ChildProcess pub(args("pub", c.pub), dir / "pub.log");
  // The reader starts only once every chunk is written (and nobody has read it).
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!std::filesystem::exists(ready)) {
    ASSERT_FALSE(pub.wait_for(0ms)) << "publisher exited early:\n" << pub.log();
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "publisher never finished writing:\n" << pub.log();
    std::this_thread::sleep_for(10ms);
  }
  ChildProcess sub(args("sub", c.sub), dir / "sub.log");
  const auto sub_rc = sub.wait_for(70s);  // > the probe's own 60 s timeout
  std::ofstream(dir / "stop") << "subscriber done\n";  // the publisher may go
  const auto pub_rc = pub.wait_for(70s);
  EXPECT_EQ(sub_rc, 0) << "subscriber log:\n" << sub.log() << "\npublisher log:\n" << pub.log();
  EXPECT_EQ(pub_rc, 0) << "publisher log:\n" << pub.log();
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

using B = dds::Backend;
INSTANTIATE_TEST_SUITE_P(Dds, LateJoinerTable,
                         ::testing::Values(Case{B::Cyclone, B::Cyclone, 164}, Case{B::FastDds, B::FastDds, 165},
                                           Case{B::Cyclone, B::FastDds, 166}, Case{B::FastDds, B::Cyclone, 167}),
                         name);

}  // namespace
