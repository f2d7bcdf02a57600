// Sweep files are strict; the point cache resumes, extends, and never reuses a corrupt or foreign
// entry; margins are found by bisection (the margin passes, one step beyond fails); divergences
// are classified against the fixed-parameter law.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "study/study.hpp"

namespace dcalnet::study {
namespace {

namespace fs = std::filesystem;
const fs::path kSrc = DCALNET_SOURCE_DIR;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(DCALNET_TEST_RUNS_DIR) / "study" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A sweep file in `dir` whose cases point at deploy/scenarios.
fs::path sweep_file(const fs::path& dir, const std::string& body) {
  const fs::path f = dir / "sweep.yaml";
  std::ofstream(f) << "cases:\n  - {scenario: " << (kSrc / "deploy/scenarios/case2.yaml").string()
                   << ", duration: 1.5}\n" << body;
  return f;
}

void expect_error(const fs::path& f, const std::string& key, const std::string& value) {
  try {
    load_sweep(f);
    FAIL() << "accepted: " << key;
  } catch (const SweepError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(f.string()), std::string::npos) << w;
    EXPECT_NE(w.find(key), std::string::npos) << w;
    EXPECT_NE(w.find("'" + value), std::string::npos) << w;
  }
}

TEST(Sweep, BadInputNamesFileKeyAndValue) {
  const fs::path d = fresh("sweep-errors");
  expect_error(sweep_file(d, "laws: [dcal]\nsped: 3\n"), "sped", "3");
  expect_error(sweep_file(d, "laws: [dcal]\ngrid: {delay_steps: []}\n"), "grid.delay_steps", "[]");
  expect_error(sweep_file(d, "laws: [dcal]\ngrid: {loss: [0, 1.5]}\n"), "grid.loss[1]", "1.5");
  expect_error(sweep_file(d, "laws: [dcal]\ngrid: {delay_steps: [-2]}\n"), "grid.delay_steps[0]", "-2");
  expect_error(sweep_file(d, "laws: [pid]\n"), "laws[0]", "pid");
  expect_error(sweep_file(d, "laws: [dcal]\naxes: {scenario.controller.gains.sigma_q: [1]}\n"),
               "scenario.controller.gains.sigma_q", "1");
  expect_error(sweep_file(d, "laws: [dcal]\ngrid: {delay_steps: [30]}\n"), "grid.delay_steps", "30");
}

TEST(Sweep, GridExpandsEveryCombination) {
  const fs::path d = fresh("sweep-grid");
  const auto s = load_sweep(sweep_file(d, "laws: [ecal, dcal]\nseeds: 3\ngrid: {delay_steps: [0, 2], loss: [0, 0.1]}\n"
                                          "axes: {scenario.controller.gains.sigma_v: [40, 80]}\n"));
  EXPECT_EQ(grid_points(s).size(), 1u * 2 * 2 * 2 * 2 * 3);
  // An axis value reaches the experiment.
  Point p = grid_points(s).back();
  EXPECT_EQ(point_experiment(s, p).scenario.gains.sigma_v, 80.0);
  EXPECT_EQ(point_experiment(s, p).scenario.duration, 1.5);
  // Burst loss: Gilbert–Elliott with the requested average rate and mean burst.
  const auto l = link_config({0, 0.0, 0.05, 4.0}, 1e-3, 0.5, true);
  EXPECT_NEAR(l.loss.stationary_loss(), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(1.0 / l.loss.p_bg, 4.0);
  // The delay split: 5 periods, half on the state link (rounded), the rest on the command link.
  EXPECT_DOUBLE_EQ(link_config({5, 0, 0, 1}, 1e-3, 0.5, true).delay_s + link_config({5, 0, 0, 1}, 1e-3, 0.5, false).delay_s,
                   5e-3);
}

TEST(Cache, ResumesAndRejectsCorruptOrForeignEntries) {
  const fs::path d = fresh("cache");
  const auto s = load_sweep(sweep_file(d, "laws: [dcal]\nseeds: 2\ngrid: {delay_steps: [0, 2], loss: [0, 0.05]}\n"));
  const auto pts = grid_points(s);
  ASSERT_EQ(pts.size(), 8u);
  Cache cache(d / "out");
  {
    Evaluator ev(s, cache);
    evaluate_all(ev, pts, 2, {}, nullptr);
    // Loss 0 is deterministic: its two seeds are one point (6 distinct).
    EXPECT_EQ(ev.stats().computed, 6);
    EXPECT_EQ(ev.stats().shared, 2);
  }
  Evaluator again(s, cache);
  const auto r = evaluate_all(again, pts, 2, {}, nullptr);
  EXPECT_EQ(again.stats().computed, 0) << "a second run computes nothing";
  EXPECT_EQ(again.stats().cached + again.stats().shared, 8);

  // Corrupt one entry, make another foreign (valid file, another point's content under this name).
  std::vector<fs::path> files;
  for (const auto& f : fs::directory_iterator(d / "out/points")) files.push_back(f.path());
  ASSERT_EQ(files.size(), 6u);
  std::ofstream(files[0]) << "{\"format\": \"dcalnet-study-point/1\", \"hash\": \"x\"";
  {
    std::ifstream in(files[2]);
    auto j = nlohmann::json::parse(in);
    j["determinant"] = j["determinant"].get<std::string>() + "x";
    j["hash"] = sha256_hex(j["determinant"].get<std::string>());
    std::ofstream(files[1]) << j.dump();  // self-consistent, but not the point this name is for
  }
  Evaluator third(s, cache);
  const auto r3 = evaluate_all(third, pts, 1, {}, nullptr);
  EXPECT_EQ(third.stats().corrupt + third.stats().foreign, 2);
  EXPECT_EQ(third.stats().computed, 2) << "both recomputed, never reused";
  auto same = [](const PointResult& x) {  // the result, without the time it took to compute
    auto j = x.to_json();
    j.erase("wall_s");
    return j.dump();
  };
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(same(*r3[i]), same(*r[i]));

  // An extended grid computes only the new points.
  const auto s2 = load_sweep(sweep_file(d, "laws: [dcal]\nseeds: 2\ngrid: {delay_steps: [0, 2, 4], loss: [0, 0.05]}\n"));
  Evaluator ext(s2, cache);
  evaluate_all(ext, grid_points(s2), 2, {}, nullptr);
  EXPECT_EQ(ext.stats().computed, 3);  // delay 4: loss 0 (one point), loss 0.05 (two seeds)
}

// The margin passes and the next delay fails (bisection to one period), and its divergence
// class is what the fixed-parameter law says.
TEST(Margins, BisectionFindsTheLastPassingDelay) {
  const fs::path d = fresh("margins");
  const auto s = load_sweep(sweep_file(d, "laws: [dcal]\nseeds: 1\ngrid: {delay_steps: [0, 40], loss: [0]}\n"
                                          "base: {plant: {max_command_age_steps: 64}}\n"));
  Cache cache(d / "out");
  Evaluator ev(s, cache);
  Margin m;
  m.case_index = 0;
  m.law = control::LawKind::DCAL;
  m.axis = "delay";
  m.criterion = Criterion::Bounded;
  refine(ev, m);
  ASSERT_EQ(m.status, "found") << "40 periods of delay must destabilise the loop within 1.5 s";
  ASSERT_TRUE(m.margin && m.first_failure);
  EXPECT_EQ(*m.first_failure, *m.margin + 1);
  Point p;
  p.law = control::LawKind::DCAL;
  p.link.delay_steps = static_cast<int>(*m.margin);
  EXPECT_TRUE(ev.get(p).bounded);
  p.link.delay_steps = static_cast<int>(*m.first_failure);
  const auto fail = ev.get(p);
  EXPECT_FALSE(fail.bounded);
  Point q = p;
  q.law = control::LawKind::DCCL;
  EXPECT_EQ(classify(ev, p, fail), ev.get(q).bounded ? "slow" : "fast");
  EXPECT_EQ(m.set_by, classify(ev, p, fail));
}

}  // namespace
}  // namespace dcalnet::study
