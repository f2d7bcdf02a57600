// Desired trajectories: exact derivatives (finite differences), the periodic move–dwell of
// SCENARIOS.md, and the DCAL table.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "model/scara_model.hpp"
#include "test_arms.hpp"
#include "trajectory/trajectory.hpp"

namespace dcalnet {
namespace {

using trajectory::DesiredSample;
using trajectory::Quintic;
using trajectory::TrajectorySpec;

TEST(Quintic, RestToRest) {
  EXPECT_EQ(Quintic::pos(0.0), 0.0);
  EXPECT_DOUBLE_EQ(Quintic::pos(1.0), 1.0);
  EXPECT_DOUBLE_EQ(Quintic::pos(0.5), 0.5);
  EXPECT_EQ(Quintic::pos(-1.0), 0.0);  // clamped
  EXPECT_EQ(Quintic::pos(2.0), 1.0);
  for (double s : {0.0, 1.0, -0.5, 1.5}) {
    EXPECT_NEAR(Quintic::vel(s), 0.0, 1e-12);
    EXPECT_NEAR(Quintic::acc(s), 0.0, 1e-12);
  }
  EXPECT_DOUBLE_EQ(Quintic::vel(0.5), 1.875);  // peak 30/16
  const double h = 1e-6;  // central FD: truncation h²·|d³/ds³| ≤ 1e-12·60, rounding 1e-10
  for (double s = 0.01; s < 1.0; s += 0.0137) {
    EXPECT_NEAR(Quintic::vel(s), (Quintic::pos(s + h) - Quintic::pos(s - h)) / (2 * h), 1e-8);
    EXPECT_NEAR(Quintic::acc(s), (Quintic::vel(s + h) - Quintic::vel(s - h)) / (2 * h), 1e-8);
  }
}

struct Case {
  const char* name;
  TrajectorySpec spec;
};

class TrajectoryDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(TrajectoryDerivatives, MatchFiniteDifferences) {
  const auto traj = trajectory::make_trajectory(GetParam().spec, 2);
  ASSERT_EQ(traj->dof(), 2);
  DesiredSample s, sp, sm;
  // h = 1e-5 s: truncation h²/6·|jerk| ≤ 1e-10·(60·A/D³ or (2πf)³A) and rounding 1e-16/h ≈ 1e-11;
  // the quintic's jerk jumps at phase boundaries, where the FD error is O(h·|Δjerk|) ≈ 1e-4.
  const double h = 1e-5;
  for (double t = 0.0013; t < 9.0; t += 0.0071) {
    traj->sample(t, s);
    traj->sample(t + h, sp);
    traj->sample(t - h, sm);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(s.vd[i], (sp.xd[i] - sm.xd[i]) / (2 * h), 1e-6) << GetParam().name << " t=" << t;
      EXPECT_NEAR(s.ad[i], (sp.vd[i] - sm.vd[i]) / (2 * h), 1e-3) << GetParam().name << " t=" << t;
    }
    EXPECT_EQ(s.xd[0], s.xd[1]);  // same profile on every joint
  }
}

TrajectorySpec spec(TrajectorySpec::Kind k) {
  TrajectorySpec s;
  s.kind = k;
  return s;
}

TrajectorySpec sinusoid() {
  TrajectorySpec s = spec(TrajectorySpec::Kind::Sinusoid);
  s.amplitude = 0.7;
  s.frequency = 0.4;
  s.phase = 0.3;
  s.offset = -0.2;
  return s;
}

INSTANTIATE_TEST_SUITE_P(Kinds, TrajectoryDerivatives,
                         ::testing::Values(Case{"move_dwell", spec(TrajectorySpec::Kind::MoveDwell)},
                                           Case{"regulation", spec(TrajectorySpec::Kind::Regulation)},
                                           Case{"sinusoid", sinusoid()}),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(MoveDwell, FollowsScenarioCycle) {
  // SCENARIOS.md cases i/ii: 0 → 1 rad in 1 s, dwell 1 s, 1 → 0 in 1 s, dwell 1 s; period 4 s.
  const auto traj = trajectory::make_trajectory(spec(TrajectorySpec::Kind::MoveDwell), 2);
  DesiredSample s;
  auto x = [&](double t) { traj->sample(t, s); return s.xd[0]; };
  EXPECT_EQ(x(0.0), 0.0);
  EXPECT_DOUBLE_EQ(x(0.5), 0.5);
  EXPECT_DOUBLE_EQ(x(1.0), 1.0);
  EXPECT_DOUBLE_EQ(x(1.7), 1.0);
  EXPECT_DOUBLE_EQ(x(2.5), 0.5);
  EXPECT_DOUBLE_EQ(x(3.0), 0.0);
  EXPECT_DOUBLE_EQ(x(3.6), 0.0);
  traj->sample(1.5, s);
  EXPECT_EQ(s.vd[0], 0.0);  // dwell: the adaptation signal becomes constant
  EXPECT_EQ(s.ad[0], 0.0);
  for (double t = 0.05; t < 4.0; t += 0.1) EXPECT_NEAR(x(t + 12.0), x(t), 1e-12) << t;  // periodic
  traj->sample(2.5, s);
  EXPECT_LT(s.vd[0], 0.0);  // moving back
}

TEST(Regulation, HoldsAfterTheMove) {
  TrajectorySpec sp = spec(TrajectorySpec::Kind::Regulation);
  sp.amplitude = 1.0;
  const auto traj = trajectory::make_trajectory(sp, 2);
  DesiredSample s;
  for (double t : {1.0, 1.5, 10.0, 59.9}) {
    traj->sample(t, s);
    EXPECT_DOUBLE_EQ(s.xd[1], 1.0);
    EXPECT_EQ(s.vd[1], 0.0);
    EXPECT_EQ(s.ad[1], 0.0);
  }
}

TEST(Trajectory, RejectsBadSpecs) {
  TrajectorySpec s = spec(TrajectorySpec::Kind::MoveDwell);
  s.move_time = 0.0;
  EXPECT_THROW(trajectory::make_trajectory(s, 2), std::invalid_argument);
  s = spec(TrajectorySpec::Kind::MoveDwell);
  s.dwell_time = -1.0;
  EXPECT_THROW(trajectory::make_trajectory(s, 2), std::invalid_argument);
  EXPECT_THROW(trajectory::make_trajectory(spec(TrajectorySpec::Kind::Regulation), 0), std::invalid_argument);
  EXPECT_EQ(trajectory::to_string(TrajectorySpec::Kind::MoveDwell), "move_dwell");
  EXPECT_EQ(trajectory::to_string(TrajectorySpec::Kind::Regulation), "regulation");
  EXPECT_EQ(trajectory::to_string(TrajectorySpec::Kind::Sinusoid), "sinusoid");
}

TEST(DcalTable, RowsAreDesiredSamplesWithTheirRegressor) {
  const model::ScaraModel arm(test::paper_arm());
  const auto traj = trajectory::make_trajectory(spec(TrajectorySpec::Kind::MoveDwell), 2);
  const auto table = trajectory::build_dcal_table(*traj, arm, 1e-3, 8.0, 17);
  EXPECT_EQ(table.id, 17u);
  EXPECT_EQ(table.n, 2);
  EXPECT_EQ(table.r, 3);
  EXPECT_EQ(table.period, 1e-3);
  ASSERT_EQ(table.rows.size(), 8000u);  // round(8 / 1e-3)
  DesiredSample s;
  Regressor W;
  for (std::size_t k = 0; k < table.rows.size(); k += 37) {
    const TableRow& row = table.rows[k];
    EXPECT_EQ(row.t, static_cast<double>(k) * 1e-3);
    traj->sample(row.t, s);
    EXPECT_EQ(row.xd, s.xd);
    EXPECT_EQ(row.vd, s.vd);
    EXPECT_EQ(row.ad, s.ad);
    arm.regressor(s.xd, s.vd, s.vd, s.ad, W);  // W(x_d, ẋ_d, ẋ_d, ẍ_d) of (50)
    ASSERT_EQ(row.Wd.rows(), 2);
    ASSERT_EQ(row.Wd.cols(), 3);
    EXPECT_EQ(row.Wd, W);  // the same function on the same inputs: bit-identical
  }
  // The last row is k = steps − 1, not t = duration.
  EXPECT_DOUBLE_EQ(table.rows.back().t, 7.999);
  EXPECT_EQ(trajectory::build_dcal_table(*traj, arm, 1e-3, 0.0026, 1).rows.size(), 3u);  // round(2.6)
  EXPECT_THROW(trajectory::build_dcal_table(*traj, arm, 0.0, 1.0, 1), std::invalid_argument);
  const auto traj3 = trajectory::make_trajectory(spec(TrajectorySpec::Kind::MoveDwell), 3);
  EXPECT_THROW(trajectory::build_dcal_table(*traj3, arm, 1e-3, 1.0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace dcalnet
