// The reproduction report's claims engine can say "does not hold": for each claim, runs that
// show it give "holds"-or-not from their numbers, and a run edited to contradict it gives
// "does not hold" (no verdict or sentence is fixed text).
#include <gtest/gtest.h>

#include <filesystem>

#include "report.hpp"
#include "scenario/scenario.hpp"

namespace dcalnet::cli {
namespace {

const std::filesystem::path kDir = DCALNET_SCENARIOS_DIR;

/// (find() returns a pointer into the vector: keep the vector alive.)
/// Short runs of cases i–iii with ECAL and DCAL (and DCCL of case ii), in memory.
const Study& base() {
  static const Study st = [] {
    Study s;
    for (int c = 1; c <= 3; ++c) {
      auto sc = scenario::load_scenario(kDir / ("case" + std::to_string(c) + ".yaml"));
      sc.duration = c == 3 ? 12.0 : 8.0;  // past the load ramp (4–8 s) and, for case iii, the move
      for (auto law : {control::LawKind::ECAL, control::LawKind::DCAL, control::LawKind::DCCL}) {
        StudyEntry e;
        e.group = "case" + std::to_string(c);
        e.law = law;
        e.key = e.group + "/" + std::string(control::to_string(law));
        e.scenario = sc;
        e.result = sim::run(sc, law);
        s.entries.push_back(std::move(e));
      }
    }
    return s;
  }();
  return st;
}

const Claim* find(const std::vector<Claim>& cs, const std::string& statement) {
  for (const auto& c : cs)
    if (c.statement.find(statement) != std::string::npos) return &c;
  return nullptr;
}

StudyEntry& entry(Study& s, const std::string& key) {
  for (auto& e : s.entries)
    if (e.key == key) return e;
  throw std::runtime_error("no entry " + key);
}

TEST(Claims, AxisTwoLargerErrorCanFail) {
  Study s = base();
  const auto cs0 = evaluate_claims(s);
  const auto* ok = find(cs0, "axis 2 has the larger tracking error");
  ASSERT_TRUE(ok);
  auto& m = entry(s, "case2/dcal").result.metrics;
  std::swap(m.rms_e(0), m.rms_e(1));
  if (m.rms_e(1) > m.rms_e(0)) std::swap(m.rms_e(0), m.rms_e(1));
  const auto cs = evaluate_claims(s);
  EXPECT_EQ(find(cs, "axis 2 has the larger tracking error")->verdict, "does not hold");
}

TEST(Claims, VelocityErrorsConvergeCanFail) {
  Study s = base();
  auto& m = entry(s, "case1/ecal").result.metrics;
  m.rms_ev_last = m.rms_ev;  // no fall at the end
  const auto cs = evaluate_claims(s);
  const auto* c = find(cs, "the velocity errors converge");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->section, "Case i");
  EXPECT_EQ(c->verdict, "does not hold") << c->evidence;
}

TEST(Claims, DcalNoDriftCanFail) {
  Study s = base();
  auto& d = entry(s, "case2/dcal").result;
  d.summary["dwell_drift"]["max"] = 10.0 * d.metrics.theta_true_final.norm();
  const auto cs = evaluate_claims(s);
  const auto* c = find(cs, "DCAL's do not");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->verdict, "does not hold") << c->evidence;
}

TEST(Claims, DesiredCompensationStableCanFail) {
  Study s = base();
  const auto cs0 = evaluate_claims(s);
  const auto* before = find(cs0, "DCCL and DCAL stay stable");
  ASSERT_TRUE(before);
  EXPECT_EQ(before->verdict, "holds") << before->evidence;
  entry(s, "case3/dccl").result.bounded = false;
  const auto cs = evaluate_claims(s);
  const auto* c = find(cs, "DCCL and DCAL stay stable");
  EXPECT_EQ(c->verdict, "does not hold");
  EXPECT_NE(c->evidence.find("case3/dccl"), std::string::npos) << c->evidence;
}

TEST(Claims, EcalUnstableCanFailAndTheorem3IsComputed) {
  Study s = base();
  const auto cs = evaluate_claims(s);
  // 12 s of case iii: the state stays bounded, so "ECAL becomes unstable" does not hold here.
  const auto* c = find(cs, "ECAL becomes unstable (the closed loop diverges)");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->verdict, entry(s, "case3/ecal").result.bounded ? "does not hold" : "holds");
  const auto* t3 = find(cs, "Theorem 3's (delay-free, sufficient) condition");
  ASSERT_TRUE(t3);
  EXPECT_NE(t3->evidence.find("b1 = "), std::string::npos) << t3->evidence;
}

}  // namespace
}  // namespace dcalnet::cli
