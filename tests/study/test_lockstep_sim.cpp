// loop::run_lockstep (`dcalnet sim --experiment`): the experiment's lockstep semantics in process.
// Its identity with the distributed lockstep run is tests/study/test_identity.cpp (label system);
// here: it reduces to the canonical in-process loop without impairment, it applies the emulated
// delays and losses exactly as documented, and it is a pure function of the experiment.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiment/experiment.hpp"
#include "linkemu/link_emulator.hpp"
#include "loop/links.hpp"
#include "loop/lockstep_sim.hpp"
#include "model/scara_model.hpp"
#include "sim/runner.hpp"
#include "trajectory/trajectory.hpp"

#include "study_test_util.hpp"

namespace dcalnet {
namespace {

namespace fs = std::filesystem;
using study_test::fresh;
using study_test::kSrc;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An experiment on case `scen` (deploy/scenarios) with `law`, `duration` and optional links.
experiment::Experiment make(const std::string& scen, const std::string& law, double duration,
                            const std::string& links_yaml = "", std::uint64_t seed = 1) {
  std::string y = "name: t\nscenario: " + (kSrc / "deploy/scenarios" / (scen + ".yaml")).string() +
                  "\nlaw: " + law + "\nmode: lockstep\nseed: " + std::to_string(seed) + "\n";
  if (!links_yaml.empty()) y += links_yaml;
  auto e = experiment::parse_experiment(y, kSrc / "deploy/experiments/t.yaml");
  e.scenario.duration = duration;
  scenario::validate(e.scenario);
  return e;
}

std::string links(const fs::path& dir, const std::string& file_text) {
  const fs::path f = dir / "links.yaml";
  std::ofstream(f) << file_text;
  return "links: {file: " + f.string() + ", state: state, command: command}\n";
}

// Row k on demand is bit for bit the stored table's row k (what the planner streams).
TEST(LockstepSim, RowsOnDemandEqualTheTable) {
  for (const char* c : {"case1", "case3"}) {
    const auto s = scenario::load_scenario(kSrc / "deploy/scenarios" / (std::string(c) + ".yaml"));
    const auto arm = sim::make_arm(s);
    const auto traj = trajectory::make_trajectory(s.trajectory, 2);
    const auto table = trajectory::build_dcal_table(*traj, *arm, s.control_period, 5.0, 1);
    TableRow row;
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      trajectory::dcal_row(*traj, *arm, s.control_period, k, row);
      const TableRow& t = table.rows[k];
      ASSERT_TRUE(row.t == t.t && row.xd == t.xd && row.vd == t.vd && row.ad == t.ad && row.Wd == t.Wd)
          << c << " row " << k;
    }
  }
}

// No impairment: the lockstep semantics are the in-process loop's (sim::run), byte for byte —
// the same identity the distributed lockstep run has with `dcalnet sim`.
TEST(LockstepSim, UnimpairedEqualsTheInProcessLoop) {
  for (const char* law : {"ecal", "dcal", "dccl"}) {
    const fs::path d = fresh(std::string("unimpaired-") + law);
    const auto e = make("case2", law, 3.0);
    sim::RunOptions ro;
    ro.out_dir = d / "sim";
    const auto a = sim::run(e.scenario, e.law, ro);
    loop::LockstepSimOptions lo;
    lo.out_dir = d / "lockstep";
    const auto b = loop::run_lockstep(e, lo);
    ASSERT_TRUE(a.complete && b.complete) << b.stop_reason;
    EXPECT_EQ(b.steps_done, 3000);
    const std::string ta = slurp(d / "sim/timeseries.csv"), tb = slurp(d / "lockstep/timeseries.csv");
    ASSERT_GT(ta.size(), 100000u);
    EXPECT_TRUE(ta == tb) << law << ": lockstep in process differs from sim::run";
    EXPECT_EQ(b.network.at("plant").at("applied_commands"), 3000);
  }
}

// A fixed delay of d steps on each link: the first command applies at step 2d (answering state 0),
// every step before holds zero torque; nothing is lost, nothing stale.
TEST(LockstepSim, FixedDelaysShiftTheApplicationByTheirSum) {
  const fs::path d = fresh("delay");
  const auto e = make("case1", "dcal", 1.0,
                      links(d, "state: {delay_s: 0.002}\ncommand: {delay_s: 0.003}\n"));
  const auto r = loop::run_lockstep(e);
  ASSERT_TRUE(r.complete);
  const auto& p = r.network.at("plant");
  // 2 ms + 3 ms at 1 kHz = 5 steps: states 0..994 are applied at 5..999, steps 0..4 hold zero.
  EXPECT_EQ(p.at("applied_commands"), 995);
  EXPECT_EQ(p.at("hold_steps"), 5);
  EXPECT_EQ(p.at("rejected").at("total"), 0);
}

// Losses: a state lost on the state link is answered by an empty command (counted, never
// applied); a command lost on the command link never reaches the plant. The counts are exactly
// the emulator's draws.
TEST(LockstepSim, LossesAreTheEmulatorsDraws) {
  const fs::path d = fresh("loss");
  const auto e = make("case2", "dcal", 2.0,
                      links(d, "state: {loss: {model: bernoulli, p: 0.05}}\n"
                               "command: {loss: {model: gilbert_elliott, p_gb: 0.01, p_bg: 0.19}}\n"),
                      7);
  const auto r = loop::run_lockstep(e);
  ASSERT_TRUE(r.complete);
  linkemu::LinkEmulator st(loop::link_config(e, loop::LinkRole::State), e.seed);
  linkemu::LinkEmulator cm(loop::link_config(e, loop::LinkRole::Command), e.seed);
  std::uint64_t lost_states = 0, lost_cmds = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const bool ls = st.decide(k).copies == 0;
    const bool lc = cm.decide(k).copies == 0;
    lost_states += ls;
    lost_cmds += !ls && lc;  // an empty answer carries no torque to lose
  }
  ASSERT_GT(lost_states, 50u);  // 5 % of 2000 ≈ 100: the test is not vacuous
  ASSERT_GT(lost_cmds, 30u);
  const auto& p = r.network.at("plant");
  EXPECT_EQ(p.at("empty_answers"), lost_states);
  EXPECT_EQ(p.at("commands_lost_emulated"), lost_cmds);
  EXPECT_EQ(p.at("applied_commands"), 2000 - lost_states - lost_cmds);
  EXPECT_EQ(r.network.at("controller").at("dropped"), lost_states);
}

// A study point's record pinned bit for bit (FNV-1a 64 of timeseries.csv): delay, jitter,
// Bernoulli and burst loss through the services' cores, recorded with main@74b36fb before the
// speed work of issue #7 §5 — the speed work must not move a bit (tests/run/test_pinned_runs.cpp
// pins the canonical loop the same way).
TEST(LockstepSim, ImpairedRunIsPinned) {
  const fs::path d = fresh("pinned");
  const auto e = make("case2", "ecal", 5.0,
                      links(d, "state: {delay_s: 0.002, jitter: {distribution: uniform, width_s: 0.002}, "
                               "loss: {model: bernoulli, p: 0.05}}\n"
                               "command: {delay_s: 0.001, loss: {model: gilbert_elliott, p_gb: 0.01, p_bg: 0.19}}\n"),
                      3);
  loop::LockstepSimOptions lo;
  lo.out_dir = d / "run";
  const auto r = loop::run_lockstep(e, lo);
  ASSERT_TRUE(r.complete) << r.stop_reason;
  const std::string ts = slurp(d / "run/timeseries.csv");
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : ts) {
    h ^= c;
    h *= 1099511628211ull;
  }
  EXPECT_EQ(h, 0xa30c4748937984b5ull) << "timeseries.csv of the impaired case ii run moved";
}

// A pure function of the experiment: the same seed gives the same file, another seed another one.
TEST(LockstepSim, SeededAndRepeatable) {
  const fs::path d = fresh("seeded");
  const std::string l = links(d, "state: {delay_s: 0.002, jitter: {distribution: uniform, width_s: 0.001}, "
                                 "loss: {model: bernoulli, p: 0.05}}\ncommand: {delay_s: 0.001}\n");
  for (int i = 0; i < 3; ++i) {
    loop::LockstepSimOptions o;
    o.out_dir = d / std::to_string(i);
    loop::run_lockstep(make("case2", "ecal", 1.0, l, i < 2 ? 3 : 4), o);
  }
  const auto a = slurp(d / "0/timeseries.csv"), b = slurp(d / "1/timeseries.csv"), c = slurp(d / "2/timeseries.csv");
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
}

}  // namespace
}  // namespace dcalnet
