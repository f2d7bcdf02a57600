// The fault schedule (label `unit`): validation names the fault and the field; network faults act
// on exactly the paths they name; in lockstep they become emulator windows that drop the steps
// inside [at, at + duration) and leave every other step's fate as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "linkemu/faults.hpp"
#include "linkemu/link_emulator.hpp"

using namespace dcalnet::linkemu;

namespace {

/// netns-3's placement: plant alone, controller + planner together, monitor on a third host.
Placement three_hosts() {
  static const std::map<std::string, std::string> where = {
      {"plant", "plant-host"}, {"controller", "control-host"}, {"planner", "control-host"},
      {"monitor", "ops-host"}};
  Placement p;
  p.host_of = [](const std::string& s) {
    auto it = where.find(s);
    return it == where.end() ? std::string() : it->second;
  };
  p.host_exists = [](const std::string& h) {
    return h == "plant-host" || h == "control-host" || h == "ops-host";
  };
  return p;
}

FaultSpec net(FaultSpec::Kind k, const std::string& target, double at, double dur) {
  FaultSpec f;
  f.kind = k;
  f.target = target;
  f.at = at;
  f.duration = dur;
  if (k == FaultSpec::Kind::Loss) f.rate = 0.05;
  if (k == FaultSpec::Kind::Burst) f.burst = 3, f.every = 10;
  return f;
}

void expect_fault_error(const std::vector<FaultSpec>& v, std::size_t index, const std::string& key,
                        const std::string& reason_part) {
  try {
    validate_faults(v, three_hosts(), 20.0);
    ADD_FAILURE() << "no error for faults[" << index << "]." << key;
  } catch (const FaultError& e) {
    EXPECT_EQ(e.index(), index) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find("faults[" + std::to_string(index) + "]." + key + " = '"),
              std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason_part), std::string::npos) << e.what();
  }
}

TEST(FaultSchedule, ValidScheduleOfEveryKindPasses) {
  std::vector<FaultSpec> v = {net(FaultSpec::Kind::Partition, "plant", 5.0, 1.0),
                              net(FaultSpec::Kind::Loss, "host:plant-host", 2.0, 10.0),
                              net(FaultSpec::Kind::Burst, "controller", 3.0, 2.0)};
  FaultSpec kill;
  kill.kind = FaultSpec::Kind::Kill;
  kill.target = "controller";
  kill.at = 4.0;
  FaultSpec hang = kill;
  hang.kind = FaultSpec::Kind::Hang;
  hang.duration = 1.0;
  FaultSpec restart = kill;
  restart.kind = FaultSpec::Kind::Restart;
  restart.target = "planner";
  v.insert(v.end(), {kill, hang, restart});
  EXPECT_NO_THROW(validate_faults(v, three_hosts(), 20.0));
  EXPECT_EQ(v[0].describe(), "partition at plant at t = 5 s for 1 s");
  EXPECT_EQ(v[1].describe(), "loss 5% at host:plant-host at t = 2 s for 10 s");
  EXPECT_EQ(hang.describe(), "hang of controller at t = 4 s for 1 s");
}

TEST(FaultSchedule, BadFaultsNameTheirIndexAndField) {
  auto f = net(FaultSpec::Kind::Loss, "plant", 1.0, 1.0);
  auto g = f;
  g.target = "plnat";
  expect_fault_error({f, g}, 1, "target", "no such service");
  g = f, g.target = "host:nowhere";
  expect_fault_error({g}, 0, "target", "no such host");
  g = f, g.rate = 0.0;
  expect_fault_error({g}, 0, "rate", "(0, 1]");
  g = f, g.rate = 1.5;
  expect_fault_error({g}, 0, "rate", "(0, 1]");
  g = f, g.duration = 0.0;
  expect_fault_error({g}, 0, "duration", "how long");
  g = f, g.at = -1.0;
  expect_fault_error({g}, 0, "at", ">= 0");
  g = f, g.at = 25.0;
  expect_fault_error({g}, 0, "at", "after the end");
  g = f, g.at = std::nan("");
  expect_fault_error({g}, 0, "at", ">= 0");
  g = f, g.burst = 3;
  expect_fault_error({g}, 0, "burst", "only for kind burst");
  g = net(FaultSpec::Kind::Burst, "plant", 1.0, 1.0), g.every = 3;
  expect_fault_error({g}, 0, "burst", "burst < every");
  g = f, g.peer = "planner", g.target = "controller";
  expect_fault_error({g}, 0, "peer", "same host");
  FaultSpec k;
  k.kind = FaultSpec::Kind::Kill;
  k.target = "controller";
  k.at = 2.0;
  k.duration = 1.0;
  expect_fault_error({k}, 0, "duration", "instantaneous");
  k.duration = 0.0, k.target = "host:plant-host";
  expect_fault_error({k}, 0, "target", "process faults name a service");
  k.target = "controller", k.peer = "plant";
  expect_fault_error({k}, 0, "peer", "only for network faults");
  k.peer = "", k.direction = FaultSpec::Direction::Out;
  expect_fault_error({k}, 0, "direction", "only for network faults");
  FaultSpec h = k;
  h.direction = FaultSpec::Direction::Both;
  h.kind = FaultSpec::Kind::Hang;
  expect_fault_error({h}, 0, "duration", "how long the hang lasts");
}

TEST(FaultSchedule, KindsAndDirectionsRoundTripThroughTheirNames) {
  for (auto k : {FaultSpec::Kind::Loss, FaultSpec::Kind::Burst, FaultSpec::Kind::Partition,
                 FaultSpec::Kind::Kill, FaultSpec::Kind::Hang, FaultSpec::Kind::Restart})
    EXPECT_EQ(fault_kind_from_string(to_string(k)), k);
  for (auto d : {FaultSpec::Direction::Both, FaultSpec::Direction::Out, FaultSpec::Direction::In})
    EXPECT_EQ(fault_direction_from_string(to_string(d)), d);
  EXPECT_FALSE(fault_kind_from_string("netem").has_value());
  EXPECT_FALSE(fault_direction_from_string("sideways").has_value());
}

TEST(FaultPaths, AFaultActsOnExactlyThePathsItNames) {
  const Placement p = three_hosts();
  const std::string P = "plant-host", C = "control-host", O = "ops-host";
  auto f = net(FaultSpec::Kind::Partition, "plant", 1.0, 1.0);
  // At the plant's host, both ways: the state (P→C) and the command (C→P) paths, and telemetry.
  EXPECT_TRUE(fault_acts_on_path(f, P, C, p));
  EXPECT_TRUE(fault_acts_on_path(f, C, P, p));
  EXPECT_TRUE(fault_acts_on_path(f, P, O, p));
  EXPECT_FALSE(fault_acts_on_path(f, C, O, p)) << "a path that does not touch the plant's host";
  EXPECT_FALSE(fault_acts_on_path(f, P, P, p)) << "a path inside one host never crosses the wire";
  f.direction = FaultSpec::Direction::Out;  // what the plant's host sends
  EXPECT_TRUE(fault_acts_on_path(f, P, C, p));
  EXPECT_FALSE(fault_acts_on_path(f, C, P, p));
  f.direction = FaultSpec::Direction::In;
  EXPECT_FALSE(fault_acts_on_path(f, P, C, p));
  EXPECT_TRUE(fault_acts_on_path(f, C, P, p));
  f.direction = FaultSpec::Direction::Both;
  f.peer = "monitor";  // only the link between the plant's and the monitor's hosts
  EXPECT_FALSE(fault_acts_on_path(f, P, C, p));
  EXPECT_TRUE(fault_acts_on_path(f, O, P, p));
  // The planner shares the controller's host: a fault "at the planner" hits the controller's links.
  auto g = net(FaultSpec::Kind::Loss, "planner", 1.0, 1.0);
  EXPECT_TRUE(fault_acts_on_path(g, P, C, p));
  FaultSpec k;
  k.kind = FaultSpec::Kind::Kill;
  k.target = "plant";
  EXPECT_FALSE(fault_acts_on_path(k, P, C, p)) << "a process fault is not on any path";
}

TEST(FaultWindows, StepsInsideTheWindowOnTheirPathsOnly) {
  const Placement p = three_hosts();
  const std::vector<FaultSpec> v = {net(FaultSpec::Kind::Partition, "plant", 5.0, 1.0),
                                    net(FaultSpec::Kind::Loss, "monitor", 2.0, 1.0)};
  const auto state = lockstep_windows(v, "plant-host", "control-host", p, 0.001);
  ASSERT_EQ(state.size(), 1u) << "the monitor's fault is not on the state path";
  EXPECT_EQ(state[0].first_seq, 5000u);  // t = 5.000 s is step 5000 …
  EXPECT_EQ(state[0].end_seq, 6000u);    // … and t = 6.000 s is the first step after the window
  EXPECT_EQ(state[0].effect, FaultWindow::Effect::Drop);
  EXPECT_EQ(state[0].fault_index, 0u);
  // A window edge between steps: [0.3005, 0.3015) at 1 ms holds steps 301 only.
  const auto w = lockstep_windows({net(FaultSpec::Kind::Partition, "plant", 0.3005, 0.001)}, "plant-host",
                                  "control-host", p, 0.001);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].first_seq, 301u);
  EXPECT_EQ(w[0].end_seq, 302u);
}

// ---- the emulator with windows ----------------------------------------------------------------

LinkConfig bernoulli(double p) {
  LinkConfig c;
  c.name = "state";
  c.loss.model = LossConfig::Model::Bernoulli;
  c.loss.p = p;
  return c;
}

TEST(FaultWindows, APartitionDropsExactlyItsStepsAndLeavesTheRestAsItWas) {
  LinkEmulator plain(bernoulli(0.1), 7), faulty(bernoulli(0.1), 7);
  faulty.set_fault_windows({FaultWindow{1000, 1500, FaultWindow::Effect::Drop, 0.0, 0, 0, 0}});
  for (std::uint64_t s = 0; s < 3000; ++s) {
    const Decision a = plain.decide(s), b = faulty.decide(s);
    if (s >= 1000 && s < 1500) {
      EXPECT_EQ(b.copies, 0) << s;
      EXPECT_TRUE(b.fault) << s;
    } else {
      // Identity: outside its window a fault changes nothing (its draws are a stream of their own).
      EXPECT_EQ(a.copies, b.copies) << s;
      EXPECT_FALSE(b.fault) << s;
    }
  }
}

TEST(FaultWindows, RandomLossInAWindowHasItsRateAndIsDeterministic) {
  constexpr std::uint64_t kN = 20000;
  LinkEmulator e1(bernoulli(0.0), 3), e2(bernoulli(0.0), 3), other_seed(bernoulli(0.0), 4);
  const FaultWindow w{0, kN, FaultWindow::Effect::Loss, 0.05, 0, 0, 0};
  e1.set_fault_windows({w});
  e2.set_fault_windows({w});
  other_seed.set_fault_windows({w});
  std::uint64_t lost = 0, differs = 0;
  for (std::uint64_t s = 0; s < kN; ++s) {
    const bool l1 = e1.decide(s).copies == 0;
    EXPECT_EQ(l1, e2.decide(s).copies == 0) << "same seed, same fate: seq " << s;
    differs += l1 != (other_seed.decide(s).copies == 0);
    lost += l1;
  }
  // Binomial(20000, 0.05): σ = 30.8 samples; 5σ = 0.0077 of the fraction.
  EXPECT_NEAR(static_cast<double>(lost) / kN, 0.05, 5.0 * std::sqrt(0.05 * 0.95 / kN));
  EXPECT_GT(differs, 0u) << "another seed gives another pattern";
}

TEST(FaultWindows, BurstLossDropsRunsCountedFromTheWindowStart) {
  LinkEmulator e(bernoulli(0.0), 1);
  e.set_fault_windows({FaultWindow{105, 205, FaultWindow::Effect::Burst, 0.0, 3, 10, 0}});
  std::uint64_t lost = 0;
  for (std::uint64_t s = 0; s < 300; ++s) {
    const bool l = e.decide(s).copies == 0;
    const bool expected = s >= 105 && s < 205 && (s - 105) % 10 < 3;
    EXPECT_EQ(l, expected) << s;
    lost += l;
  }
  EXPECT_EQ(lost, 30u);
  EXPECT_THROW(e.set_fault_windows({FaultWindow{0, 10, FaultWindow::Effect::Burst, 0.0, 3, 3, 0}}),
               std::invalid_argument);
  EXPECT_THROW(e.set_fault_windows({FaultWindow{10, 5, FaultWindow::Effect::Drop, 0.0, 0, 0, 0}}),
               std::invalid_argument);
}

TEST(FaultWindows, GilbertElliottOutsideTheWindowIsUnchanged) {
  LinkConfig ge;
  ge.name = "command";
  ge.loss.model = LossConfig::Model::GilbertElliott;
  ge.loss.p_gb = 0.02;
  ge.loss.p_bg = 0.3;
  LinkEmulator plain(ge, 11), faulty(ge, 11);
  faulty.set_fault_windows({FaultWindow{200, 400, FaultWindow::Effect::Drop, 0.0, 0, 0, 0}});
  for (std::uint64_t s = 0; s < 2000; ++s) {
    const Decision a = plain.decide(s), b = faulty.decide(s);
    if (s < 200 || s >= 400) {
      EXPECT_EQ(a.copies, b.copies) << s;
    }
  }
}

}  // namespace
