// An experiment's network faults in lockstep (label `unit`): they act through the link emulators
// on the steps inside their window [at, at + duration) and nowhere else — in process here
// (loop::run_lockstep = `dcalnet sim --experiment`); tests/faults/test_lockstep_faults_dds.cpp
// shows the distributed lockstep run writes the same bytes. Process faults cannot run in process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiment/experiment.hpp"
#include "linkemu/faults.hpp"
#include "linkemu/link_emulator.hpp"
#include "loop/links.hpp"
#include "loop/lockstep_sim.hpp"
#include "loop/monitor_core.hpp"

namespace dcalnet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSrc = DCALNET_SOURCE_DIR;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(DCALNET_TEST_RUNS_DIR) / "faults" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The first `n` lines of a text.
std::string head(const std::string& text, std::size_t n) {
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n && pos != std::string::npos; ++i) {
    pos = text.find('\n', pos);
    if (pos != std::string::npos) ++pos;
  }
  return text.substr(0, pos);
}

constexpr double kPeriod = 0.001;   ///< case ii's control period [s]
constexpr std::uint64_t kSteps = 4000;  ///< 4 s of case ii
constexpr std::uint64_t kSafeHoldAfter = 50;  ///< PlantPolicy::safe_hold_after default [periods]

/// 4 s of case ii with DCAL, seed 7, no links file (the links pass everything), and `faults`.
experiment::Experiment make(const std::string& faults_yaml) {
  std::string y = "name: lockstep-faults\nscenario: " + (kSrc / "deploy/scenarios/case2.yaml").string() +
                  "\nlaw: dcal\nmode: lockstep\nseed: 7\n";
  if (!faults_yaml.empty()) y += "faults:\n" + faults_yaml;
  auto e = experiment::parse_experiment(y, kSrc / "deploy/experiments/lockstep-faults.yaml");
  e.scenario.duration = 4.0;
  scenario::validate(e.scenario);
  return e;
}

struct SimRun {
  loop::LockstepSimResult r;
  std::string csv;
  json plant;
};

SimRun run(const experiment::Experiment& e, const std::string& name) {
  const fs::path dir = fresh(name);
  loop::LockstepSimOptions o;
  o.out_dir = dir;
  SimRun out{loop::run_lockstep(e, o), "", nullptr};
  out.csv = slurp(dir / "timeseries.csv");
  out.plant = out.r.network.at("plant");
  return out;
}

std::uint64_t u(const json& j, const char* k) { return j.at(k).get<std::uint64_t>(); }

/// Seqs of [first, end) that an emulator of `link` with the experiment's windows on path
/// src → dst drops — computed here from linkemu alone, independently of the services' wiring.
std::uint64_t drops(const experiment::Experiment& e, const char* link, const std::string& src,
                    const std::string& dst, std::uint64_t first, std::uint64_t end,
                    const std::vector<bool>* skip = nullptr, std::vector<bool>* mark = nullptr) {
  linkemu::LinkConfig c;
  c.name = link;
  linkemu::LinkEmulator emu(c, e.seed);
  emu.set_fault_windows(linkemu::lockstep_windows(e.faults, src, dst, loop::experiment_placement(e), kPeriod));
  std::uint64_t n = 0;
  for (std::uint64_t k = first; k < end; ++k) {
    const bool lost = emu.decide(k).copies == 0;
    if (mark) (*mark)[k] = lost;
    if (lost && !(skip && (*skip)[k])) ++n;
  }
  return n;
}

class LockstepFaults : public ::testing::Test {
 protected:
  // ctest runs each test in a process of its own, in parallel: the shared run gets its own folder.
  static void SetUpTestSuite() { clean_ = new SimRun(run(make(""), "no-fault-" + std::to_string(::getpid()))); }
  static void TearDownTestSuite() {
    delete clean_;
    fs::remove_all(fs::path(DCALNET_TEST_RUNS_DIR) / "faults" / ("no-fault-" + std::to_string(::getpid())));
  }
  static SimRun* clean_;
};
SimRun* LockstepFaults::clean_ = nullptr;

TEST_F(LockstepFaults, WithoutFaultsNothingIsLostOrHeld) {
  ASSERT_TRUE(clean_->r.complete) << clean_->r.stop_reason;
  EXPECT_EQ(u(clean_->plant, "empty_answers"), 0u);
  EXPECT_EQ(u(clean_->plant, "commands_lost_emulated"), 0u);
  EXPECT_EQ(u(clean_->plant, "safe_hold_steps"), 0u);
  EXPECT_EQ(u(clean_->plant, "longest_outage_steps"), 0u);
}

// A 1 s partition of the plant's host (both directions) from t = 1 s: states 1000..1999 never
// reach the controller (each answered by an empty command), the plant holds for exactly those
// 1000 periods — safe hold from the 51st (plant.safe_hold_after) — and resumes at step 2000.
TEST_F(LockstepFaults, APartitionOfThePlantDropsExactlyTheStepsOfItsWindow) {
  const auto e = make("  - {at: 1.0, duration: 1.0, kind: partition, target: plant}\n");
  const SimRun f = run(e, "partition");
  ASSERT_EQ(f.r.steps_done, static_cast<long>(kSteps)) << f.r.stop_reason;
  EXPECT_EQ(u(f.plant, "empty_answers"), 1000u);  // 1 s / 1 ms
  EXPECT_EQ(u(f.plant, "commands_lost_emulated"), 0u) << "an empty answer carries no torque to lose";
  EXPECT_EQ(u(f.plant, "longest_outage_steps"), 1000u);
  EXPECT_EQ(u(f.plant, "safe_hold_episodes"), 1u);
  EXPECT_EQ(u(f.plant, "safe_hold_steps"), 1000u - kSafeHoldAfter);
  // Before the window the run is the fault-free one, byte for byte (header + rows 0..999); at
  // row 1000 the fault acts.
  EXPECT_EQ(head(f.csv, 1001), head(clean_->csv, 1001));
  EXPECT_NE(head(f.csv, 1002), head(clean_->csv, 1002));
  // The monitor did not wait for estimates that could not come, and every row is in.
  EXPECT_TRUE(f.r.complete) << f.r.stop_reason;
  EXPECT_EQ(f.r.network.at("monitor").at("forced_rows").get<std::uint64_t>(), 0u);
  // Deterministic: a re-run writes the same bytes.
  EXPECT_EQ(run(e, "partition-again").csv, f.csv);
}

// `direction: in` at the plant: only what the plant receives (the commands) is cut; the states
// still reach the controller, which answers each one, and the plant loses every answer.
TEST_F(LockstepFaults, ADirectionalPartitionCutsOnlyThatDirection) {
  const SimRun f = run(make("  - {at: 1.0, duration: 1.0, kind: partition, target: plant, direction: in}\n"),
                    "partition-in");
  EXPECT_EQ(u(f.plant, "empty_answers"), 0u);
  EXPECT_EQ(u(f.plant, "commands_lost_emulated"), 1000u);
  EXPECT_EQ(u(f.plant, "longest_outage_steps"), 1000u);
  EXPECT_EQ(u(f.plant, "safe_hold_steps"), 1000u - kSafeHoldAfter);
  EXPECT_EQ(head(f.csv, 1001), head(clean_->csv, 1001));
}

// 30 % loss at the plant's host for 0.5 s from t = 2.5 s: the steps lost are exactly the
// emulator's draws inside the window (recomputed here from linkemu), none outside it.
TEST_F(LockstepFaults, ALossWindowLosesItsOwnDrawsAndNothingOutside) {
  const auto e = make("  - {at: 2.5, duration: 0.5, kind: loss, target: plant, rate: 0.3}\n");
  const SimRun f = run(e, "loss");
  std::vector<bool> state_lost(kSteps, false);
  const std::uint64_t states = drops(e, "state", "plant", "controller", 0, kSteps, nullptr, &state_lost);
  // A command answering a lost state is empty: only the others can be lost on the command link.
  const std::uint64_t cmds = drops(e, "command", "controller", "plant", 0, kSteps, &state_lost);
  EXPECT_EQ(drops(e, "state", "plant", "controller", 0, 2500), 0u);
  EXPECT_EQ(drops(e, "state", "plant", "controller", 3000, kSteps), 0u);
  EXPECT_EQ(u(f.plant, "empty_answers"), states);
  EXPECT_EQ(u(f.plant, "commands_lost_emulated"), cmds);
  // Binomial(500, 0.3): mean 150, sd 10.2; (100, 200) is ±4.9 sd — and the draws are fixed by
  // the seed, so this only guards against a window that is empty or misplaced.
  EXPECT_GT(states, 100u);
  EXPECT_LT(states, 200u);
  EXPECT_GT(cmds, 50u);  // Binomial(≈350, 0.3): mean ≈105, sd ≈8.6
  EXPECT_EQ(head(f.csv, 2501), head(clean_->csv, 2501));
  EXPECT_NE(f.csv, clean_->csv);
}

// Only the two emulated links exist in lockstep (state, command); telemetry is reliable and the
// run is in virtual time, so a fault on the monitor's host changes no byte.
TEST_F(LockstepFaults, AFaultOffThePlantControllerPathsChangesNothing) {
  const SimRun f = run(make("  - {at: 1.0, duration: 1.0, kind: partition, target: monitor}\n"
                         "  - {at: 2.0, duration: 1.0, kind: loss, target: planner, rate: 0.5}\n"),
                    "partition-monitor");
  EXPECT_EQ(f.csv, clean_->csv);
}

TEST_F(LockstepFaults, ProcessFaultsAreRefusedInProcessNamingTheFault) {
  const auto e = make("  - {at: 1.0, duration: 1.0, kind: partition, target: plant}\n"
                      "  - {at: 2.0, kind: kill, target: controller}\n");
  try {
    loop::check_in_process(e);
    FAIL() << "a kill fault was accepted in process";
  } catch (const std::invalid_argument& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("lockstep-faults.yaml: faults[1]"), std::string::npos) << m;
    EXPECT_NE(m.find("kill of controller"), std::string::npos) << m;
  }
  EXPECT_THROW(loop::run_lockstep(e), std::invalid_argument);
  // A network fault naming a service that does not run: the loader already names it.
  EXPECT_THROW(make("  - {at: 1.0, duration: 1.0, kind: partition, target: nobody}\n"), experiment::ExperimentError);
}

// host:<name> targets: a file that places no process leaves the placement to `launch --hosts`, so
// it loads (the hosts file is checked at launch); in process there are no such hosts, so `sim
// --experiment` refuses it naming the fault. A file that places its processes itself must name
// one of its hosts when it loads.
TEST_F(LockstepFaults, AHostTargetIsLeftToTheHostsFileUnlessTheFilePlacesItsProcesses) {
  const std::string host_fault = "  - {at: 1.0, duration: 1.0, kind: loss, target: \"host:plant-host\", rate: 0.05}\n";
  const auto e = make(host_fault);
  try {
    loop::check_in_process(e);
    FAIL() << "a host:<name> fault with no such host ran in process";
  } catch (const std::invalid_argument& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("faults[0]"), std::string::npos) << m;
    EXPECT_NE(m.find("no such host"), std::string::npos) << m;
  }
  // Placed by the file: its own hosts only.
  const std::string head = "name: lockstep-faults\nscenario: " + (kSrc / "deploy/scenarios/case2.yaml").string() +
                           "\nlaw: dcal\nmode: lockstep\nseed: 7\nprocesses: {plant: {host: robot1}}\nfaults:\n";
  const fs::path where = kSrc / "deploy/experiments/lockstep-faults.yaml";
  EXPECT_NO_THROW((void)experiment::parse_experiment(
      head + "  - {at: 1.0, duration: 1.0, kind: loss, target: \"host:robot1\", rate: 0.05}\n", where));
  try {
    (void)experiment::parse_experiment(head + host_fault, where);
    FAIL() << "host:plant-host accepted in a file that places the plant on robot1";
  } catch (const experiment::ExperimentError& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("faults[0].target"), std::string::npos) << m;
    EXPECT_NE(m.find("host:plant-host"), std::string::npos) << m;
  }
}

// The monitor's aligner: a row whose state the emulator dropped needs no later estimate.
TEST(StepAlignerStateLost, RowsOfLostStatesAreEmittedWithoutWaitingForALaterEstimate) {
  const auto count_rows = [](bool with_predicate) {
    ParamVec th0 = ParamVec::Zero(3);
    loop::StepAligner a(2, 3, th0, 8192);
    if (with_predicate) a.set_state_lost([](std::uint64_t k) { return k >= 5; });
    for (std::uint64_t k = 0; k < 10; ++k) {
      dds::PlantTruthMsg t;
      t.seq = k;
      t.q = t.qd = Vec::Zero(2);
      t.theta = th0;
      a.add_truth(t);
      dds::TorqueCommandMsg ap;
      ap.seq = k;
      ap.tau = Vec::Zero(2);
      a.add_applied(ap);
      if (k < 5) {
        dds::ParamEstimateMsg est;
        est.seq = k;
        est.theta_hat = th0;
        a.add_estimate(est);
      }
    }
    int n = 0;
    loop::AlignedRow row;
    while (a.next(row)) ++n;
    return n;
  };
  EXPECT_EQ(count_rows(false), 5);  // rows 5..9 wait: an estimate might still come
  EXPECT_EQ(count_rows(true), 10);
}

}  // namespace
}  // namespace dcalnet
