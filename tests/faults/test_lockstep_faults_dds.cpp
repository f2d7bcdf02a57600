// Network faults in lockstep over DDS (label `system`): `dcalnet launch FILE --mode lockstep` with a
// 1 s partition of the plant and a 30 % loss window writes the same timeseries.csv, byte for byte,
// as the in-process run (loop::run_lockstep = `dcalnet sim --experiment`), on Cyclone and on mixed
// vendors — the faults act through the services' link emulators on the steps of their windows
// (tests/faults/test_lockstep_faults.cpp shows which steps). `dcalnet sim --experiment` refuses a
// process fault (exit 2, naming faults[i]).
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>

#include "experiment/experiment.hpp"
#include "loop/lockstep_sim.hpp"
#include "system_util.hpp"

namespace dcalnet::systest {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

constexpr const char* kFaults =
    "faults:\n"
    "  - {at: 1.0, duration: 1.0, kind: partition, target: plant}\n"
    "  - {at: 2.5, duration: 0.5, kind: loss, target: plant, rate: 0.3}\n";

struct FaultCase {
  const char* name;
  const char* backend;
  const char* processes;
  int domain;
};
void PrintTo(const FaultCase& c, std::ostream* os) { *os << c.name; }

class LockstepFaultsDds : public ::testing::TestWithParam<FaultCase> {};

TEST_P(LockstepFaultsDds, TheDistributedRunLosesTheSameStepsAsTheInProcessOne) {
  const auto& c = GetParam();
  const fs::path dir = fresh_dir(std::string("lockstep-faults-") + c.name);
  const KeepOnFailure keep(dir);
  const fs::path scen = write_scenario(dir, "case2", 4.0);
  const fs::path exp = write_experiment(dir, {std::string("lockstep-faults-") + c.name, scen, "dcal", "lockstep",
                                              c.backend, c.domain, std::string("seed: 7\n") + kFaults + c.processes});
  const auto e = experiment::load_experiment(exp);
  loop::LockstepSimOptions o;
  o.out_dir = dir / "in-process";
  const auto ref = loop::run_lockstep(e, o);
  ASSERT_TRUE(ref.complete) << ref.stop_reason;
  const json& rp = ref.network.at("plant");
  // The faults acted in process (exact figures: tests/faults/test_lockstep_faults.cpp).
  ASSERT_GE(rp.at("empty_answers").get<std::uint64_t>(), 1000u);  // the 1000 partitioned states at least
  ASSERT_EQ(rp.at("longest_outage_steps").get<std::uint64_t>(), 1000u);

  const fs::path run = dir / "run";
  Launch l(exp, run, {"--timeout", "240", "--stall-timeout", "30"});
  const auto st = l.wait(260s);
  ASSERT_TRUE(st) << "launch did not finish\n" << l.log_text();
  // 950 of 4000 periods in safe hold > outcome.max_safe_hold_fraction (1 %): degraded, exit 4.
  EXPECT_EQ(st->code, 4) << st->text() << "\n" << l.log_text();
  const std::string a = read_file(dir / "in-process/timeseries.csv");
  const std::string b = read_file(run / "timeseries.csv");
  ASSERT_GT(a.size(), 100000u);  // 4001 rows of 17 columns
  if (a != b) {
    EXPECT_EQ(compare_csv(read_csv(dir / "in-process/timeseries.csv"), read_csv(run / "timeseries.csv")), "");
    FAIL() << "the distributed lockstep run with faults differs from the in-process one\n" << l.log_text();
  }
  // The plant's own counters agree with the in-process ones, and the launcher logged both faults
  // as emulated at their exact plant times.
  const json net = read_json(run / "network.json");
  const json& p = net.at("plant");
  for (const char* k : {"empty_answers", "commands_lost_emulated", "safe_hold_steps", "longest_outage_steps",
                        "lockstep_timeouts"})
    EXPECT_EQ(p.at(k), rp.at(k)) << k;
  const json lj = read_json(run / "launcher.json");
  ASSERT_EQ(lj.at("faults").size(), 2u) << lj.dump();
  for (const auto& f : lj.at("faults")) {
    EXPECT_EQ(f.at("how"), "emulated") << f.dump();
    EXPECT_EQ(f.at("begin_plant_t"), f.at("at")) << f.dump();
  }
  EXPECT_EQ(lj.value("outcome", std::string()), "degraded") << lj.dump();
  std::printf("[ lockstep faults %-7s ] identical; empty answers %s, commands lost %s, safe hold %s\n", c.name,
              p.at("empty_answers").dump().c_str(), p.at("commands_lost_emulated").dump().c_str(),
              p.at("safe_hold_steps").dump().c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Vendors, LockstepFaultsDds,
    ::testing::Values(FaultCase{"cyclone", "cyclone", "", 74},
                      FaultCase{"mixed", "cyclone",
                                "processes: {planner: {backend: fastdds}, plant: {backend: fastdds}, "
                                "controller: {backend: cyclone}}\n",
                                76}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(LockstepFaultsCli, SimRefusesAProcessFaultNamingIt) {
  const fs::path dir = fresh_dir("lockstep-faults-sim-kill");
  const KeepOnFailure keep(dir);
  const fs::path scen = write_scenario(dir, "case2", 2.0);
  const fs::path exp = write_experiment(
      dir, {"sim-kill", scen, "dcal", "lockstep", "cyclone", 78,
            "faults:\n  - {at: 0.5, duration: 0.5, kind: partition, target: plant}\n"
            "  - {at: 1.0, kind: kill, target: controller}\n"});
  const fs::path log = dir / "sim.log";
  launcher::Child sim(launcher::SpawnSpec{
      "sim", {(bin_dir() / "dcalnet").string(), "sim", "--experiment", exp.string(), "--out", (dir / "out").string(),
              "--no-figures"},
      log, {}});
  const auto st = sim.wait_for(60s);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->code, 2) << read_file(log);
  const std::string text = read_file(log);
  EXPECT_NE(text.find("faults[1]"), std::string::npos) << text;
  EXPECT_NE(text.find("kill of controller"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "out" / "timeseries.csv")) << "bad input must not start a run";
}

}  // namespace
}  // namespace dcalnet::systest
