// Every IDL type round-trips between two separate processes with bit-identical values, in every
// direction: Cyclone→Cyclone, Fast→Fast, Cyclone→Fast, Fast→Cyclone (dds_probe pub and sub).
// Domain ids 100..147: one per (direction, type); 162 for the user-configuration test.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "dds_test_util.hpp"

namespace dds = dcalnet::dds;
using dcalnet::test::ChildProcess;
using namespace std::chrono_literals;

namespace {

struct Case {
  dds::Backend pub, sub;
  std::string type;
  int domain;
  int count;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << dds::to_string(c.pub) << "->" << dds::to_string(c.sub) << " " << c.type << " domain " << c.domain;
}

std::vector<Case> all_cases() {
  // Every topic type of the IDL (a new type or field is covered without an edit here). 50
  // samples of each cover every vector length and special value of the generated probes (their
  // patterns repeat with periods <= 24); tables send 24 chunks of 0..400 rows with all n, r.
  std::vector<std::string> types;
#define DCALNET_ROUNDTRIP_TYPE(T) types.emplace_back(#T);
  DCALNET_DDS_TOPIC_TYPES(DCALNET_ROUNDTRIP_TYPE)
#undef DCALNET_ROUNDTRIP_TYPE
  using B = dds::Backend;
  const std::array<std::pair<B, B>, 4> dirs{{{B::Cyclone, B::Cyclone},
                                             {B::FastDds, B::FastDds},
                                             {B::Cyclone, B::FastDds},
                                             {B::FastDds, B::Cyclone}}};
  // Domains 100 + 12 * direction + type: 100..147 (test_dds_qos.cpp starts at 150).
  EXPECT_LE(types.size(), 12U) << "more topic types than domain ids reserved for them";
  std::vector<Case> out;
  for (std::size_t d = 0; d < dirs.size(); ++d)
    for (std::size_t t = 0; t < types.size(); ++t)
      out.push_back({dirs[d].first, dirs[d].second, types[t], static_cast<int>(100 + 12 * d + t),
                     types[t] == "TableChunkMsg" ? 24 : 50});
  return out;
}

std::string name(const ::testing::TestParamInfo<Case>& info) {
  const auto& c = info.param;
  return std::string(dds::to_string(c.pub)) + "_to_" + std::string(dds::to_string(c.sub)) + "_" + c.type;
}

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, EverySampleArrivesBitIdentical) {
  const Case& c = GetParam();
  DCALNET_SKIP_UNLESS_BUILT(c.pub);
  DCALNET_SKIP_UNLESS_BUILT(c.sub);
  const std::string tag = name({c, 0});
  const auto dir = dcalnet::test::log_dir(tag);
  auto args = [&](const char* role, dds::Backend b) {
    return std::vector<std::string>{dcalnet::test::kProbe, role, "--backend", std::string(dds::to_string(b)),
                                    "--type", c.type, "--domain", std::to_string(c.domain),
                                    "--topic", dcalnet::test::unique_topic(tag), "--qos",
                                    dcalnet::test::kTestQos.string(), "--profile", "roundtrip",
                                    "--count", std::to_string(c.count), "--timeout-ms", "30000",
                                    "--stop-file", (dir / "stop").string()};
  };
  // Publisher first: transient-local keep-all, so the subscriber gets everything whenever it
  // matches; the publisher stays until the subscriber has acknowledged and left.
  ChildProcess pub(args("pub", c.pub), dir / "pub.log");
  ChildProcess sub(args("sub", c.sub), dir / "sub.log");
  // 40 s > the probes' own 30 s timeout, so they report before being killed.
  const auto sub_rc = sub.wait_for(40s);
  std::ofstream(dir / "stop") << "subscriber done\n";  // the publisher may go
  const auto pub_rc = pub.wait_for(40s);
  EXPECT_EQ(sub_rc, 0) << "subscriber log:\n" << sub.log() << "\npublisher log:\n" << pub.log();
  EXPECT_EQ(pub_rc, 0) << "publisher log:\n" << pub.log();
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Dds, RoundTrip, ::testing::ValuesIn(all_cases()), name);

}  // namespace

namespace {

// A user's CYCLONEDDS_URI replaces dcalnet's transport (honour_user_config, the default), with a
// warning. The user file here is itself loopback-only, so netguard still sees nothing leave.
// Domain id 162.
TEST(UserConfig, CycloneDdsUriIsHonouredWithAWarning) {
  const auto dir = dcalnet::test::log_dir("user_config");
  const auto xml = dir / "cyclone.xml";
  std::ofstream(xml) << R"(<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">)"
                     << R"(<General><Interfaces><NetworkInterface name="lo"/></Interfaces>)"
                     << R"(<AllowMulticast>false</AllowMulticast></General>)"
                     << R"(<Discovery><Peers><Peer address="127.0.0.1"/></Peers>)"
                     << R"(<ParticipantIndex>auto</ParticipantIndex></Discovery>)"
                     << "</Domain></CycloneDDS>\n";
  ::setenv("CYCLONEDDS_URI", ("file://" + xml.string()).c_str(), 1);  // inherited by the children
  auto args = [&](const char* role) {
    return std::vector<std::string>{dcalnet::test::kProbe, role, "--backend", "cyclone", "--type", "HeartbeatMsg",
                                    "--domain", "162", "--topic", dcalnet::test::unique_topic("user_config"),
                                    "--qos", dcalnet::test::kTestQos.string(), "--count", "5",
                                    "--timeout-ms", "30000", "--stop-file", (dir / "stop").string()};
  };
  ChildProcess pub(args("pub"), dir / "pub.log");
  ChildProcess sub(args("sub"), dir / "sub.log");
  ::unsetenv("CYCLONEDDS_URI");
  const auto sub_rc = sub.wait_for(40s);
  std::ofstream(dir / "stop") << "subscriber done\n";
  const auto pub_rc = pub.wait_for(40s);
  EXPECT_EQ(sub_rc, 0) << sub.log();
  EXPECT_EQ(pub_rc, 0) << pub.log();
  for (auto* p : {&pub, &sub})
    EXPECT_NE(p->log().find("CYCLONEDDS_URI is set"), std::string::npos) << p->log();
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
