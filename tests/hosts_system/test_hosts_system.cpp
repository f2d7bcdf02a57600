// `dcalnet launch EXP --hosts deploy/hosts/netns-3.yaml` (label `hosts`: root, serial, under
// netguard in deploy/test.sh): the four services on three network-namespace hosts that the launch
// makes and removes itself (plant alone on plant-host, controller + planner on control-host,
// monitor + the launcher on ops-host), their DDS traffic crossing veths and a switch namespace.
//
//  - Identity: a case ii lockstep run there writes the same timeseries.csv, byte for byte, as the
//    in-process run (loop::run_lockstep = `dcalnet sim --experiment`), on Cyclone, Fast DDS and
//    mixed vendors: where the services run changes nothing but the wire.
//  - Faults of an experiment's `faults:` (issue "What must hold"), realtime at 1 kHz, each fault
//    at t = 3 s of an 8 s case ii run: controller killed / hung 1 s → the plant enters its safe
//    hold within its configured periods (plant.safe_hold_after) and the loop resumes; planner
//    killed → the controller keeps running on the table it holds; monitor restarted → its record
//    is complete or the gap is reported; the plant's host partitioned 1 s → safe hold, resumes;
//    5 % random wire loss at the plant's host → launcher.json reports per reliable topic the wire
//    drops, the repairs and what the application still lost.
//  - Two launches --hosts of one hosts file: each in namespaces of its own; on the hosts of a
//    `dcalnet hosts up` the second refuses (exit 2), naming the first.
// Every test checks that the launch left no namespace behind.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <vector>
#include <ostream>
#include <string>

#include "experiment/experiment.hpp"
#include "hosts/netns.hpp"
#include "loop/lockstep_sim.hpp"
#include "system_util.hpp"

namespace dcalnet::systest {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

fs::path hosts_file() { return source_dir() / "deploy/hosts/netns-3.yaml"; }

/// Namespaces a launcher (pid) made: "dcalnet-<pid>-<host>" (services/hosts/netns.hpp).
std::vector<std::string> namespaces_of(pid_t launcher) {
  std::vector<std::string> out;
  const std::string prefix = "dcalnet-" + std::to_string(launcher) + "-";
  for (const auto& n : hosts::list_namespaces())
    if (n.rfind(prefix, 0) == 0) out.push_back(n);
  return out;
}

class HostsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "namespace hosts need root";
  }
};

/// One hosted launch to its end: its exit status, the run folder's JSON files; the namespaces it
/// made are gone afterwards.
struct HostedRun {
  launcher::ExitStatus status;
  json network, summary, launcher;
  std::string log;
};

HostedRun run_hosted(const fs::path& exp, const fs::path& run, std::vector<std::string> extra = {}) {
  extra.insert(extra.end(), {"--hosts", hosts_file().string(), "--timeout", "240", "--stall-timeout", "30"});
  Launch l(exp, run, extra);
  const auto st = l.wait(260s);
  HostedRun r;
  r.log = l.log_text();
  EXPECT_TRUE(st) << "launch did not finish\n" << r.log;
  if (!st) return r;
  r.status = *st;
  // Its guardian removed every namespace it made (the launcher waits for that before it exits).
  EXPECT_EQ(namespaces_of(l.pid()).size(), 0u) << "namespaces left behind";
  if (fs::exists(run / "network.json")) r.network = read_json(run / "network.json");
  if (fs::exists(run / "summary.json")) r.summary = read_json(run / "summary.json");
  if (fs::exists(run / "launcher.json")) r.launcher = read_json(run / "launcher.json");
  return r;
}

/// A string member ("" if absent or not a string).
std::string text_of(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return "";
  const json& v = j.at(key);
  return v.is_string() ? v.get<std::string>() : std::string();
}

int restarts_of(const json& launcher, const std::string& name) {
  for (const auto& p : launcher.at("processes"))
    if (p.at("name") == name) return p.at("restarts").get<int>();
  ADD_FAILURE() << "no process " << name << " in launcher.json";
  return -1;
}

// ---- the lockstep identity on three namespace hosts -------------------------------------------

struct IdentityCase {
  const char* name;
  const char* backend;
  const char* processes;  ///< extra YAML: per-process backends
};
void PrintTo(const IdentityCase& c, std::ostream* os) { *os << c.name; }

class HostsIdentity : public HostsTest, public ::testing::WithParamInterface<IdentityCase> {};

TEST_P(HostsIdentity, ThreeNamespaceHostsReproduceTheInProcessRun) {
  const auto& c = GetParam();
  const fs::path dir = fresh_dir(std::string("hosts-identity-") + c.name);
  const KeepOnFailure keep(dir);
  // 4 s of case ii (4000 lockstep steps): the payload ramp starts and every disturbance acts; a
  // semantic difference between the two paths shows within the first steps.
  const fs::path scen = write_scenario(dir, "case2", 4.0);
  const fs::path exp = write_experiment(dir, {std::string("hosts-identity-") + c.name, scen, "dcal", "lockstep",
                                              c.backend, 40, std::string("seed: 7\n") + c.processes});
  const auto e = experiment::load_experiment(exp);
  loop::LockstepSimOptions o;
  o.out_dir = dir / "in-process";
  const auto ref = loop::run_lockstep(e, o);
  ASSERT_TRUE(ref.complete) << ref.stop_reason;

  const fs::path run = dir / "run";
  const HostedRun r = run_hosted(exp, run);
  ASSERT_TRUE(r.status.ok()) << r.status.text() << "\n" << r.log;
  const std::string a = read_file(dir / "in-process/timeseries.csv");
  const std::string b = read_file(run / "timeseries.csv");
  ASSERT_GT(a.size(), 100000u);  // 4001 rows of 17 columns
  if (a != b) {
    EXPECT_EQ(compare_csv(read_csv(dir / "in-process/timeseries.csv"), read_csv(run / "timeseries.csv")), "");
    FAIL() << "the run on namespace hosts differs from the in-process one";
  }
  // The services really ran on their hosts and talked over the switch (not vacuous).
  const json& h = r.launcher.at("hosts");
  EXPECT_EQ(h.at("placement").at("plant"), "plant-host");
  EXPECT_EQ(h.at("placement").at("controller"), "control-host");
  EXPECT_EQ(h.at("placement").at("monitor"), "ops-host");
  for (const char* host : {"plant-host", "control-host"}) {
    const json& p = h.at("wire").at("ports").at(host);
    // A joint_state and a torque_command per step cross the plant's and the controller's ports
    // (the control domain is never batched): more than one frame per step.
    EXPECT_GT(p.at("udp_frames_sent").get<long>() + p.at("udp_frames_received").get<long>(), 4000) << host;
  }
  {
    // The monitor's host gets the telemetry, which goes in batches (transport telemetry_batch_ms):
    // fewer frames than samples, but every sample's bytes — param_estimate, plant_truth and
    // applied_torque at each of the 4 000 steps, > 100 bytes each.
    const json& p = h.at("wire").at("ports").at("ops-host");
    EXPECT_GT(p.at("udp_bytes_received").get<long>(), 3 * 4000 * 100) << p.dump();
  }
  for (const auto& p : r.launcher.at("processes")) {
    const auto& cmd = p.at("command");
    ASSERT_GE(cmd.size(), 4u);
    EXPECT_EQ(cmd[1], "netns") << p.at("name") << " was not started in its host's namespace";
  }
  std::printf("[ hosts identity %-8s ] identical over 4000 steps on 3 namespace hosts\n", c.name);
}

constexpr const char* kMixed =
    "processes: {planner: {backend: fastdds}, plant: {backend: fastdds}, controller: {backend: cyclone}}\n";

INSTANTIATE_TEST_SUITE_P(Vendors, HostsIdentity,
                         ::testing::Values(IdentityCase{"cyclone", "cyclone", ""},
                                           IdentityCase{"fastdds", "fastdds", ""},
                                           IdentityCase{"mixed", "cyclone", kMixed}),
                         [](const auto& p) { return std::string(p.param.name); });

// ---- faults ---------------------------------------------------------------------------------

/// An 8 s realtime case ii run on the three hosts with `faults` (YAML list) and more YAML.
HostedRun fault_run(const std::string& name, const std::string& faults, const std::string& extra) {
  const fs::path dir = fresh_dir("hosts-fault-" + name);
  const fs::path scen = write_scenario(dir, "case2", 8.0);
  const fs::path exp = write_experiment(dir, {"fault-" + name, scen, "dcal", "realtime", "cyclone", 50,
                                              "faults:\n" + faults + extra});
  HostedRun r = run_hosted(exp, dir / "run");
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  return r;
}

constexpr std::uint64_t kSafeHoldAfter = 50;  ///< PlantPolicy::safe_hold_after default [periods]
constexpr std::uint64_t kSteps = 8000;        ///< 8 s at 1 kHz

/// The plant's own outage figures must show: an outage of at least `min_outage` periods, a safe
/// hold entered within safe_hold_after periods of it (every period of the longest outage beyond
/// the first safe_hold_after was in safe hold), and every period accounted for.
void expect_safe_hold(const json& plant, std::uint64_t min_outage) {
  const auto outage = plant.at("longest_outage_steps").get<std::uint64_t>();
  const auto safe = plant.at("safe_hold_steps").get<std::uint64_t>();
  EXPECT_GE(outage, min_outage) << plant.dump();
  EXPECT_GE(plant.at("safe_hold_episodes").get<std::uint64_t>(), 1u);
  EXPECT_GE(safe + kSafeHoldAfter, outage) << "safe hold came later than safe_hold_after periods into the outage";
  // Each period applies a new command, holds the last one, or is in safe hold: one of the three.
  EXPECT_EQ(plant.at("applied_commands").get<std::uint64_t>() + plant.at("hold_steps").get<std::uint64_t>() + safe,
            plant.at("steps_done").get<std::uint64_t>());
  EXPECT_EQ(plant.at("steps_done").get<std::uint64_t>(), kSteps);
}

/// The run spent more than 1 % of its periods in safe hold (OutcomePolicy default): degraded, 4.
void expect_degraded_by_safe_hold(const HostedRun& r) {
  EXPECT_EQ(r.status.code, 4) << r.status.text() << "\n" << r.log;
  EXPECT_EQ(text_of(r.launcher, "outcome"), "degraded");
  EXPECT_NE(text_of(r.launcher, "reason").find("safe hold"), std::string::npos) << text_of(r.launcher, "reason");
}

TEST_F(HostsTest, AKilledControllerPutsThePlantInSafeHoldAndTheLoopResumesOnRestart) {
  const HostedRun r = fault_run("kill", "  - {at: 3.0, kind: kill, target: controller}\n",
                                // Chunks of 100 rows, as tests/system's restart test: with 1000-row
                                // chunks a restarted controller was seen to fail "table row 1999
                                // is not in the window" (the late joiner's table window).
                                "table_chunk_rows: 100\nprocesses: {controller: {restart: true}}\n");
  ASSERT_FALSE(r.network.is_null()) << r.log;
  const json& p = r.network.at("plant");
  // The restarted controller needs a DDS discovery and its table window: ≥ 100 ms without commands.
  expect_safe_hold(p, 100);
  EXPECT_EQ(restarts_of(r.launcher, "controller"), 1);
  // At most one command is applied per period, so before the kill at most 3000: more than 4000
  // applied means the restarted controller drove the plant for over 1000 periods.
  EXPECT_GT(p.at("applied_commands").get<std::uint64_t>(), 4000u);
  EXPECT_TRUE(r.launcher.at("faults").at(0).at("begun").get<bool>());
  expect_degraded_by_safe_hold(r);
  std::printf("[ fault kill ] outage %s periods, safe hold %s, applied %s of %llu\n",
              p.at("longest_outage_steps").dump().c_str(), p.at("safe_hold_steps").dump().c_str(),
              p.at("applied_commands").dump().c_str(), static_cast<unsigned long long>(kSteps));
}

TEST_F(HostsTest, AHungControllerPutsThePlantInSafeHoldAndNoStaleCommandIsAppliedAfterItWakes) {
  const HostedRun r = fault_run("hang", "  - {at: 3.0, duration: 1.0, kind: hang, target: controller}\n", "");
  ASSERT_FALSE(r.network.is_null()) << r.log;
  const json& p = r.network.at("plant");
  // 1 s stopped = 1000 periods; the launcher acts on its own estimate of plant time (heartbeats
  // every 250 ms, extrapolated on its 20 ms tick), so allow 20 % less.
  expect_safe_hold(p, 800);
  EXPECT_EQ(restarts_of(r.launcher, "controller"), 0) << "a hang is not a death";
  // Woken, the controller answers the states it had queued: the plant may apply none of them
  // twice or out of order — an answer not newer than the applied one is `older`, one more than
  // max_command_age_steps old is `stale`; both are counted and never applied. Hence each of the
  // 8000 periods applied at most one new command (the identity above), and the loop resumed:
  // more than 3000 (before) + 1000 applied.
  EXPECT_GT(p.at("applied_commands").get<std::uint64_t>(), 4000u);
  EXPECT_EQ(r.network.at("monitor").at("duplicates").get<std::uint64_t>(), 0u);
  const json& f = r.launcher.at("faults").at(0);
  EXPECT_NEAR(f.at("end_plant_t").get<double>() - f.at("begin_plant_t").get<double>(), 1.0, 0.1);
  expect_degraded_by_safe_hold(r);
  const json& rej = p.at("rejected");
  std::printf("[ fault hang ] outage %s periods, safe hold %s; after the wake rejected stale %s, older %s\n",
              p.at("longest_outage_steps").dump().c_str(), p.at("safe_hold_steps").dump().c_str(),
              rej.at("stale").dump().c_str(), rej.at("older").dump().c_str());
}

TEST_F(HostsTest, AKilledPlannerLeavesTheControllerRunningOnTheTableItHolds) {
  // The planner restarts (a planner that fails for good aborts a run); while it is gone the
  // controller must not miss a row and the plant must not miss a command.
  // The loop's two services run SCHED_FIFO, as a deployment that cares about its loop would: the
  // restarted planner (a process start plus its table) then cannot take the loop's CPU. Without
  // it, on the shared 2-core VM the plant was starved (358–1 219 overruns of its own tick, 1–7
  // safe-hold episodes) while the table assertions below held: the machine's doing, not the
  // design's. A machine that refuses SCHED_FIFO warns and runs as before.
  const HostedRun r = fault_run("planner", "  - {at: 3.0, kind: kill, target: planner}\n",
                                "processes: {planner: {restart: true}, plant: {realtime: {priority: 60}},\n"
                                "            controller: {realtime: {priority: 60}}}\n");
  ASSERT_FALSE(r.network.is_null()) << r.log;
  EXPECT_TRUE(r.status.ok() || r.status.code == 4) << r.status.text() << "\n" << r.log;
  EXPECT_EQ(restarts_of(r.launcher, "planner"), 1);
  const json& c = r.network.at("controller");
  EXPECT_EQ(c.at("missing_rows").get<std::uint64_t>(), 0u);
  EXPECT_EQ(c.at("rows_missing").get<std::uint64_t>(), 0u);
  EXPECT_EQ(c.at("table_gaps").get<std::uint64_t>(), 0u);
  const json& p = r.network.at("plant");
  EXPECT_EQ(p.at("safe_hold_episodes").get<std::uint64_t>(), 0u) << p.dump();
  std::printf("[ fault planner ] controller answered %s, missing rows 0, plant safe hold 0\n",
              c.at("answered").dump().c_str());
}

// Disabled: it fails today — the restarted monitor waits for row 0 (the plant's truth is volatile,
// the rows before it came are gone), records 0 of 8000 rows and overwrites the first life's
// timeseries.csv(.partial) with its empty record: the run ends "failed" with the record lost.
// The monitor must keep its first life's rows and report the gap; then enable this test.
TEST_F(HostsTest, ARestartedMonitorLeavesACompleteRecordOrReportsItsGapExactly) {
  const fs::path dir = fresh_dir("hosts-fault-monitor");
  const KeepOnFailure keep(dir);
  const fs::path scen = write_scenario(dir, "case2", 8.0);
  const fs::path exp = write_experiment(dir, {"fault-monitor", scen, "dcal", "realtime", "cyclone", 50,
                                              "faults:\n  - {at: 3.0, kind: restart, target: monitor}\n"});
  const HostedRun r = run_hosted(exp, dir / "run");
  ASSERT_FALSE(r.network.is_null()) << r.log;
  EXPECT_EQ(restarts_of(r.launcher, "monitor"), 1);
  const json& m = r.network.at("monitor");
  EXPECT_EQ(m.at("lives"), 2);
  const auto rows = m.at("rows").get<std::uint64_t>();
  const auto gap_rows = m.at("gap_rows").get<std::uint64_t>();
  // Every one of the 8000 steps is a row of the record or in a reported gap, none in both.
  EXPECT_EQ(rows + gap_rows, kSteps) << m.dump();
  // One outage, one gap [from, to): from the first life's last flushed row to the second life's
  // first complete step. The restart came at plant time >= 3 s (the schedule; the launcher's
  // plant time lags the plant's), and a killed monitor loses at most its last second of rows
  // (it flushes every 0.5 s) — so the gap begins in [2000, …); the second life joins before the
  // end of the run (it has 5 s for its start, discovery and join).
  ASSERT_EQ(m.at("gaps").size(), 1u) << m.dump();
  const auto from = m.at("gaps")[0].at("from").get<std::uint64_t>(), to = m.at("gaps")[0].at("to").get<std::uint64_t>();
  EXPECT_EQ(to - from, gap_rows);
  EXPECT_GE(from, 2000u) << m.dump();
  EXPECT_LT(to, kSteps) << "the second life recorded nothing";
  const auto begun = r.launcher.at("faults").at(0).at("begin_plant_t").get<double>();
  EXPECT_LE(static_cast<double>(from), begun * 1000.0 + 1000.0) << "rows after the kill cannot be the first life's";
  // launcher.json and summary.json report the same record.
  EXPECT_EQ(r.launcher.at("record").at("gaps"), m.at("gaps"));
  EXPECT_EQ(r.launcher.at("record").at("rows"), rows);
  EXPECT_EQ(r.summary.at("record").at("gaps"), m.at("gaps"));
  // The file itself: the first life's rows were not truncated — steps 0 … from−1, then to … 7999.
  const std::string csv = read_file(dir / "run/timeseries.csv");
  std::vector<double> t;
  for (std::size_t p = csv.find('\n'); p != std::string::npos && p + 1 < csv.size(); p = csv.find('\n', p + 1))
    t.push_back(std::strtod(csv.c_str() + p + 1, nullptr));
  ASSERT_EQ(t.size(), rows);
  ASSERT_GT(from, 0u);
  EXPECT_NEAR(t[0], 0.0, 1e-9);
  EXPECT_NEAR(t[from - 1], 1e-3 * static_cast<double>(from - 1), 1e-9) << "the last row before the gap";
  EXPECT_NEAR(t[from], 1e-3 * static_cast<double>(to), 1e-9) << "the first row after the gap";
  EXPECT_NEAR(t.back(), 1e-3 * static_cast<double>(kSteps - 1), 1e-9);
  EXPECT_FALSE(fs::exists(dir / "run/timeseries.csv.prev"));
  EXPECT_FALSE(fs::exists(dir / "run/timeseries.csv.partial"));
  std::printf("[ fault monitor ] rows %llu + gap %llu = %llu steps; gap [%llu, %llu), restart at plant t %.3f s\n",
              static_cast<unsigned long long>(rows), static_cast<unsigned long long>(gap_rows),
              static_cast<unsigned long long>(rows + gap_rows), static_cast<unsigned long long>(from),
              static_cast<unsigned long long>(to), begun);
}

TEST_F(HostsTest, APartitionOfThePlantsHostPutsItInSafeHoldAndTheLoopResumes) {
  const HostedRun r = fault_run("partition", "  - {at: 3.0, duration: 1.0, kind: partition, target: plant}\n", "");
  ASSERT_FALSE(r.network.is_null()) << r.log;
  const json& p = r.network.at("plant");
  // 1 s cut off = 1000 periods; the launcher's plant time is an estimate (see the hang): 20 % less.
  expect_safe_hold(p, 800);
  EXPECT_GT(p.at("applied_commands").get<std::uint64_t>(), 4000u);  // as for the hang
  const json& f = r.launcher.at("faults").at(0);
  EXPECT_EQ(f.at("how"), "wire");
  // The rule dropped frames both ways (the plant's 1 kHz state alone: ~1000 frames).
  EXPECT_GT(f.at("wire").at("dropped").get<long>(), 500) << f.dump();
  EXPECT_EQ(restarts_of(r.launcher, "plant"), 0);
  expect_degraded_by_safe_hold(r);
  std::printf("[ fault partition ] outage %s periods, safe hold %s, wire dropped %s of %s frames\n",
              p.at("longest_outage_steps").dump().c_str(), p.at("safe_hold_steps").dump().c_str(),
              f.at("wire").at("dropped").dump().c_str(), f.at("wire").at("seen").dump().c_str());
}

// Random wire loss of 5 % at the plant's host, in a realtime run: launcher.json
// hosts.wire.reliable gives, per reliable control-domain topic crossing the wire, the data frames
// the switch counted and dropped, the repairs, and what the reader's link statistics still lost.
// (The exact best-effort identity, 20 000 samples, is test_wire_loss.cpp's.)
TEST_F(HostsTest, WireLossAtThePlantsHostIsReportedAsWireDropsRepairsAndWhatTheApplicationLost) {
  // target: plant = at the plant's host (plant-host, where it is alone).
  const HostedRun r = fault_run("loss", "  - {at: 1.0, duration: 6.0, kind: loss, rate: 0.05, target: plant}\n", "");
  ASSERT_FALSE(r.launcher.is_null()) << r.log;
  // 5 % of the frames at plant-host is no reason to stop the loop (the plant answers from its hold).
  EXPECT_TRUE(r.status.ok() || r.status.code == 4) << r.status.text() << "\n" << r.log;
  const json& f = r.launcher.at("faults").at(0);
  EXPECT_EQ(f.at("how"), "wire");
  // Over 6 s the rule sees > 12 000 frames (1 kHz state and command alone; the telemetry goes in
  // batches): σ of the fraction ≤ 0.2 %, so the issue's ± 1 % is ≥ 5σ.
  EXPECT_GT(f.at("wire").at("seen").get<std::uint64_t>(), 12000u) << f.dump();
  EXPECT_NEAR(f.at("wire").at("fraction").get<double>(), 0.05, 0.01) << f.dump();
  const json& rel = r.launcher.at("hosts").at("wire").at("reliable");
  ASSERT_EQ(rel.size(), 2u) << rel.dump();
  for (const auto& t : rel) {
    SCOPED_TRACE(t.dump());
    const auto sent = t.at("wire_sent").get<std::uint64_t>(), dropped = t.at("wire_dropped").get<std::uint64_t>();
    const auto written = t.at("written").get<std::uint64_t>(), lost = t.at("app_lost").get<std::uint64_t>();
    // 1 kHz for 8 s: thousands of samples, each at least one data frame on the wire.
    EXPECT_GT(written, 4000u);
    EXPECT_GE(sent, written - lost) << "a sample the reader got crossed the switch";
    EXPECT_LE(dropped, sent);
    // 5 % of ~6000 frames in the window: hundreds dropped (> 100 is > 10σ below the mean of ~300).
    EXPECT_GT(dropped, 100u);
    // Reliable: the reader loses no more than the wire dropped ...
    EXPECT_LE(lost, dropped);
    // ... and every dropped data frame was sent again (a repair) or is a sample the reader lost:
    // one sample per frame, so delivered samples (written − lost) <= frames delivered (sent −
    // dropped). With the loop's keep-last-1 profiles at 1 kHz a newer sample has replaced a lost
    // one before the reader's NACK comes back (the writer answers with a GAP): the repairs are 0
    // and every drop is a loss — measured, not assumed (test_wire_loss shows the repairs of a
    // keep-last-1000 topic).
    EXPECT_GE(t.at("repairs").get<std::uint64_t>() + lost, dropped);
    std::printf("[ fault loss ] %s %s -> %s: written %llu, wire %llu data frames, %llu dropped, repairs %llu, "
                "app lost %llu\n",
                t.at("topic").dump().c_str(), t.at("from").dump().c_str(), t.at("to").dump().c_str(),
                static_cast<unsigned long long>(written),
                static_cast<unsigned long long>(sent), static_cast<unsigned long long>(dropped),
                static_cast<unsigned long long>(t.at("repairs").get<std::uint64_t>()),
                static_cast<unsigned long long>(lost));
  }
  // The telemetry flow the plant's truth and applied torque share (with its heartbeats and stats):
  // printed beside what the monitor missed of them.
  const json& tf = r.launcher.at("hosts").at("wire").at("flows").at("telemetry/plant-host>ops-host");
  std::printf("[ fault loss ] telemetry plant-host -> ops-host: %s data frames, %s dropped; monitor missed truth %s, "
              "applied %s\n",
              tf.at("sent").dump().c_str(), tf.at("dropped").dump().c_str(),
              r.network.at("monitor").at("truth_missing").dump().c_str(),
              r.network.at("monitor").at("applied_missing").dump().c_str());
  std::printf("[ fault loss ] rule: dropped %s of %s frames at plant-host (%.3f %%)\n",
              f.at("wire").at("dropped").dump().c_str(), f.at("wire").at("seen").dump().c_str(),
              100.0 * f.at("wire").at("fraction").get<double>());
}

// ---- two launches --hosts at once ------------------------------------------------------------

// Without a `dcalnet hosts up`, each launch --hosts makes namespaces of its own (named by its
// PID): a second one of the same hosts file runs beside the first and never touches its hosts.
TEST_F(HostsTest, ASecondHostedLaunchRunsInNamespacesOfItsOwnAndLeavesTheFirstsAlone) {
  const fs::path dir = fresh_dir("hosts-two-launches");
  const KeepOnFailure keep(dir);
  const fs::path scen = write_scenario(dir, "case2", 12.0);
  const fs::path exp_a = write_experiment(dir, {"two-a", scen, "dcal", "realtime", "cyclone", 50, "robot_id: 1\n"});
  const fs::path exp_b = write_experiment(dir, {"two-b", scen, "dcal", "lockstep", "cyclone", 50, "robot_id: 2\n"});
  const std::vector<std::string> hosted{"--hosts", hosts_file().string(), "--timeout", "240", "--stall-timeout", "60"};
  Launch a(exp_a, dir / "a", hosted);
  ASSERT_TRUE(a.wait_for_log("services Ready", 120s)) << a.log_text();
  const auto ns_a = namespaces_of(a.pid());
  ASSERT_EQ(ns_a.size(), 4u) << "three hosts and the switch";
  std::vector<std::string> extra = hosted;
  extra.insert(extra.end(), {"--duration", "1"});
  Launch b(exp_b, dir / "b", extra);
  const auto sb = b.wait(240s);
  ASSERT_TRUE(sb) << b.log_text();
  EXPECT_EQ(sb->code, 0) << sb->text() << "\n" << b.log_text();
  EXPECT_EQ(namespaces_of(b.pid()).size(), 0u) << "B removed its own namespaces";
  const json jb = read_json(dir / "b/launcher.json");
  EXPECT_NE(jb.at("hosts").at("switch").dump(), "\"dcalnet-" + std::to_string(a.pid()) + "-switch\"");
  EXPECT_TRUE(jb.at("isolation").at("busy_seen").empty()) << "B's own namespaces carry nobody else";
  // A is still running on its hosts: none of them was touched.
  const bool a_running = !a.child().status();
  if (a_running) {
    EXPECT_EQ(namespaces_of(a.pid()), ns_a);
  }
  const auto sa = a.wait(240s);
  ASSERT_TRUE(sa) << a.log_text();
  // A is realtime on a machine that also ran B: a degraded outcome (4) is load, not B's doing.
  EXPECT_TRUE(sa->ok() || sa->code == 4) << sa->text() << "\n" << a.log_text();
  const json ja = read_json(dir / "a/launcher.json");
  EXPECT_GT(ja.at("plant_t_last").get<double>(), 11.0) << "A ran to its end (12 s)";
  EXPECT_TRUE(a_running) << "A ended before B: the overlap this test needs did not happen";
}

// On the hosts of a `dcalnet hosts up` both launches would share one network: the second one
// hears the first in its launcher's host and refuses (exit 2), naming it, before it touches the
// switch (its wire table, the first's counters and faults).
TEST_F(HostsTest, ASecondLaunchOnHostsAnotherLaunchUsesRefusesNamingIt) {
  const fs::path dir = fresh_dir("hosts-attached-twice");
  const KeepOnFailure keep(dir);
  const fs::path scen = write_scenario(dir, "case2", 10.0);
  const fs::path exp_a = write_experiment(dir, {"shared-a", scen, "dcal", "realtime", "cyclone", 50, "robot_id: 1\n"});
  const fs::path exp_b = write_experiment(dir, {"shared-b", scen, "dcal", "realtime", "cyclone", 50, "robot_id: 2\n"});
  const std::string cli = (bin_dir() / "dcalnet").string();
  ASSERT_EQ(std::system((cli + " hosts up " + hosts_file().string() + " > /dev/null 2>&1").c_str()), 0);
  struct Down {
    std::string cmd;
    ~Down() { [[maybe_unused]] const int rc = std::system(cmd.c_str()); }
  } down{cli + " hosts down " + hosts_file().string() + " > /dev/null 2>&1"};
  const std::vector<std::string> hosted{"--hosts", hosts_file().string(), "--timeout", "240", "--stall-timeout", "60"};
  Launch a(exp_a, dir / "a", hosted);
  ASSERT_TRUE(a.wait_for_log("services Ready", 120s)) << a.log_text();
  Launch b(exp_b, dir / "b", hosted);
  const auto sb = b.wait(120s);
  ASSERT_TRUE(sb) << b.log_text();
  EXPECT_EQ(sb->code, 2) << sb->text() << "\n" << b.log_text();
  const std::string lb = b.log_text();
  EXPECT_NE(lb.find("experiment 'shared-a'"), std::string::npos) << lb;
  EXPECT_NE(lb.find("pid "), std::string::npos) << lb;
  EXPECT_NE(lb.find("hosts up"), std::string::npos) << lb;
  EXPECT_FALSE(fs::exists(dir / "b")) << "B made its run folder";
  const auto sa = a.wait(240s);
  ASSERT_TRUE(sa) << a.log_text();
  EXPECT_TRUE(sa->ok() || sa->code == 4) << sa->text() << "\n" << a.log_text();
  // A's wire table was never replaced: its per-port counters cover the whole run.
  const json ja = read_json(dir / "a/launcher.json");
  EXPECT_GT(ja.at("hosts").at("wire").at("ports").at("plant-host").at("udp_frames_sent").get<long>(), 9000)
      << "10 s of 1 kHz joint_state alone";
}

TEST_F(HostsTest, ARealtimeWireFaultWithoutNamespaceHostsIsBadInput) {
  const fs::path dir = fresh_dir("hosts-fault-nowire");
  const KeepOnFailure keep(dir);
  const fs::path scen = write_scenario(dir, "case2", 2.0);
  const fs::path exp = write_experiment(dir, {"fault-nowire", scen, "dcal", "realtime", "cyclone", 60,
                                              "faults:\n  - {at: 1.0, duration: 0.5, kind: partition, target: plant}\n"});
  Launch l(exp, dir / "run", {"--timeout", "60"});
  const auto st = l.wait(90s);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->code, 2) << l.log_text();
  EXPECT_NE(l.log_text().find("faults[0]"), std::string::npos) << l.log_text();
  EXPECT_NE(l.log_text().find("namespace hosts"), std::string::npos) << l.log_text();
}

}  // namespace
}  // namespace dcalnet::systest
