// Write batching (TransportConfig::write_batch_ms, the services' telemetry participants): a
// batching writer's stream arrives whole, bit-identical and in order, the last sample included
// although no write follows it (the participant's flusher sends it), on a Cyclone and on a Fast DDS
// reader; and on Cyclone it really travels in fewer datagrams than samples (this network
// namespace's Udp OutDatagrams, /proc/net/snmp, over the run). Domain ids 148, 149, 168, 169.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "dds_test_util.hpp"

namespace dds = dcalnet::dds;
using dcalnet::test::ChildProcess;
using namespace std::chrono_literals;

namespace {

/// UDP datagrams sent in this network namespace so far (every process of it).
long long udp_out_datagrams() {
  std::ifstream f("/proc/net/snmp");
  std::string line, header;
  while (std::getline(f, line)) {
    if (line.rfind("Udp:", 0) != 0) continue;
    if (header.empty()) {
      header = line;
      continue;
    }
    std::istringstream hs(header), vs(line);
    std::string name, value;
    while (hs >> name && vs >> value)
      if (name == "OutDatagrams") return std::stoll(value);
  }
  return -1;
}

struct StreamRun {
  int pub_rc = -1, sub_rc = -1;
  long long datagrams = -1;
  std::string logs;
};

/// `count` JointStateMsg at 1 kHz from a Cyclone pub (batching `batch_ms`) to a `sub` reader in
/// another process (in-process readers are served without the network), QoS `profile` of the
/// test QoS file.
StreamRun stream(int domain, int batch_ms, dds::Backend sub_backend, const std::string& profile, int count,
                 const std::string& tag) {
  const auto dir = dcalnet::test::log_dir(tag);
  auto args = [&](const char* role, dds::Backend b) {
    std::vector<std::string> a{dcalnet::test::kProbe, role, "--backend", std::string(dds::to_string(b)),
                               "--type", "JointStateMsg", "--domain", std::to_string(domain),
                               "--topic", dcalnet::test::unique_topic(tag), "--qos",
                               dcalnet::test::kTestQos.string(), "--profile", profile,
                               "--count", std::to_string(count), "--timeout-ms", "30000", "--stop-file", (dir / "stop").string()};
    if (std::string(role) == "pub") a.insert(a.end(), {"--batch-ms", std::to_string(batch_ms), "--period-us", "1000"});
    return a;
  };
  StreamRun r;
  const long long before = udp_out_datagrams();
  {
    ChildProcess sub(args("sub", sub_backend), dir / "sub.log");
    ChildProcess pub(args("pub", dds::Backend::Cyclone), dir / "pub.log");
    r.sub_rc = sub.wait_for(40s).value_or(-1);  // > the probes' own 30 s timeout: they report first
    std::ofstream(dir / "stop") << "subscriber done\n";
    r.pub_rc = pub.wait_for(40s).value_or(-1);
    r.logs = "publisher log:\n" + pub.log() + "\nsubscriber log:\n" + sub.log();
  }
  r.datagrams = udp_out_datagrams() - before;
  if (r.pub_rc == 0 && r.sub_rc == 0) std::filesystem::remove_all(dir);
  return r;
}

TEST(WriteBatch, BatchedStreamArrivesWholeOnBothVendors) {
  for (const auto& [sub, domain] : {std::pair{dds::Backend::Cyclone, 168}, std::pair{dds::Backend::FastDds, 169}}) {
    if (!dcalnet::test::backend_built(sub)) continue;
    const StreamRun r = stream(domain, 10, sub, "roundtrip", 300, std::string("batch_to_") + std::string(dds::to_string(sub)));
    // reliable, transient-local: the sub checks every index once, bit-identical, in order: the last one came by the flusher
    EXPECT_EQ(r.sub_rc, 0) << r.logs;
    EXPECT_EQ(r.pub_rc, 0) << r.logs;
  }
}

TEST(WriteBatch, FewerDatagramsThanSamples) {
  if (udp_out_datagrams() < 0) GTEST_SKIP() << "/proc/net/snmp has no Udp OutDatagrams";
  // reliable and volatile: every sample counted is one the reader had matched for (a best-effort
  // reader may miss the first ones, written before it matched the writer)
  const StreamRun plain = stream(148, 0, dds::Backend::Cyclone, "reliable", 1000, "batch_off");
  const StreamRun batched = stream(149, 10, dds::Backend::Cyclone, "reliable", 1000, "batch_10ms");
  ASSERT_EQ(plain.sub_rc, 0) << plain.logs;
  ASSERT_EQ(batched.sub_rc, 0) << batched.logs;
  // Both runs carry the same discovery and acknowledgement traffic; the data alone is 1000
  // datagrams without batching and about 1 s / 10 ms = 100 with it (a stall that bunches samples
  // makes it fewer still). Seen here: 1210-1213 against 317-323. Half is far from both.
  std::printf("UDP datagrams sent: %lld without batching, %lld with 10 ms batching (1000 samples)\n", plain.datagrams,
              batched.datagrams);
  EXPECT_GE(plain.datagrams, 1000) << "each unbatched sample is a datagram";
  EXPECT_LT(batched.datagrams * 2, plain.datagrams);
}

}  // namespace
