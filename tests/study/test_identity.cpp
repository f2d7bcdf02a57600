// The identity a study rests on (label `system`): for an impaired experiment, the in-process
// lockstep run (loop::run_lockstep, what `dcalnet sim --experiment` and `dcalnet study` run) writes
// the same timeseries.csv, byte for byte, as `dcalnet launch FILE --mode lockstep` — planner,
// controller, plant and monitor as separate processes over DDS — on Cyclone, Fast DDS and mixed
// vendors, for delay + jitter, Bernoulli loss and burst (Gilbert–Elliott) loss. No tolerance: every
// double crosses DDS as its bits and both sides make the same seeded per-seq decisions, so any
// difference is a semantic difference between the two paths.
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>

#include "experiment/experiment.hpp"
#include "loop/lockstep_sim.hpp"
#include "system_util.hpp"

namespace dcalnet::systest {
namespace {

using namespace std::chrono_literals;

struct IdentityCase {
  const char* name;
  const char* preset;  ///< deploy/links/<preset>.yaml
  const char* law;
  const char* backend;
  const char* processes;  ///< extra YAML: per-process backends
  int domain;
};
void PrintTo(const IdentityCase& c, std::ostream* os) { *os << c.name; }

class Identity : public ::testing::TestWithParam<IdentityCase> {};

TEST_P(Identity, InProcessLockstepEqualsTheDistributedRun) {
  const auto& c = GetParam();
  const fs::path dir = fresh_dir(std::string("identity-") + c.name);
  const KeepOnFailure keep(dir);
  // 4 s of case ii: the payload ramp starts, every disturbance acts, and the presets produce tens
  // of delayed/lost samples on each link (enough for a semantic difference to show up).
  const fs::path scen = write_scenario(dir, "case2", 4.0);
  const std::string extra = std::string("links: {file: ") +
                            (source_dir() / "deploy/links" / (std::string(c.preset) + ".yaml")).string() +
                            ", state: state, command: command}\nseed: 11\n" + c.processes;
  const fs::path exp = write_experiment(
      dir, {std::string("identity-") + c.name, scen, c.law, "lockstep", c.backend, c.domain, extra});

  const auto e = experiment::load_experiment(exp);
  loop::LockstepSimOptions o;
  o.out_dir = dir / "in-process";
  const auto ref = loop::run_lockstep(e, o);
  // A run may diverge (the degraded preset's ~10-period delay exceeds ECAL's margin in case ii):
  // the identity covers its end too, and the launcher must say "diverged" (exit 3).
  ASSERT_TRUE(ref.complete || !ref.bounded) << ref.stop_reason;

  const fs::path run = dir / "run";
  Launch l(exp, run, {"--timeout", "240", "--stall-timeout", "30"});
  const auto st = l.wait(260s);
  ASSERT_TRUE(st) << "launch did not finish\n" << l.log_text();
  if (ref.bounded) {
    ASSERT_TRUE(st->ok()) << st->text() << "\n" << l.log_text();
  } else {
    ASSERT_EQ(st->code, 3) << "in process the run diverged: " << ref.stop_reason << "\n" << st->text();
  }

  const std::string a = read_file(dir / "in-process/timeseries.csv");
  const std::string b = read_file(run / "timeseries.csv");
  ASSERT_GT(a.size(), ref.bounded ? 100000u : 1000u);
  if (a != b) {
    EXPECT_EQ(compare_csv(read_csv(dir / "in-process/timeseries.csv"), read_csv(run / "timeseries.csv")), "");
    FAIL() << "the distributed lockstep run differs from the in-process one";
  }
  // The impairment really acted on this run (the test is not vacuous).
  const auto& p = ref.network.at("plant");
  const long lost = p.at("empty_answers").get<long>() + p.at("commands_lost_emulated").get<long>();
  const long held = p.at("hold_steps").get<long>();
  EXPECT_GT(lost + held, 20) << p.dump();
  std::printf("[ identity %-16s ] identical; %ld lost, %ld held steps; in process %.2f s\n", c.name, lost,
              held, ref.wall_s);
}

constexpr const char* kMixed =
    "processes: {planner: {backend: fastdds}, plant: {backend: fastdds}, controller: {backend: cyclone}}\n";

INSTANTIATE_TEST_SUITE_P(
    Presets, Identity,
    ::testing::Values(
        IdentityCase{"cyclone_jitter", "delay_2ms_jitter_1ms", "dcal", "cyclone", "", 150},
        IdentityCase{"cyclone_loss", "loss_5pct", "ecal", "cyclone", "", 152},
        IdentityCase{"cyclone_burst", "burst_loss", "dcal", "cyclone", "", 154},
        IdentityCase{"fastdds_jitter", "delay_2ms_jitter_1ms", "ecal", "fastdds", "", 156},
        IdentityCase{"fastdds_loss", "loss_5pct", "dcal", "fastdds", "", 158},
        IdentityCase{"fastdds_burst", "burst_loss", "ecal", "fastdds", "", 160},
        IdentityCase{"mixed_jitter", "delay_2ms_jitter_1ms", "dcal", "cyclone", kMixed, 162},
        IdentityCase{"mixed_loss", "loss_5pct", "ecal", "cyclone", kMixed, 164},
        IdentityCase{"mixed_burst", "burst_loss", "dcal", "cyclone", kMixed, 166},
        // Duplicates and reordering on top of jitter and burst loss.
        IdentityCase{"cyclone_degraded", "degraded", "ecal", "cyclone", "", 168}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace dcalnet::systest
