#include "trajectory/trajectory.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dcalnet::trajectory {
namespace {

[[noreturn]] void bad(const std::string& key, double value, const char* rule) {
  throw std::invalid_argument("TrajectorySpec: " + key + " = " + std::to_string(value) + " (" +
                              rule + ")");
}

void fill(DesiredSample& out, int n, double x, double v, double a) {
  out.xd.setConstant(n, x);
  out.vd.setConstant(n, v);
  out.ad.setConstant(n, a);
}

/// A·Quintic((t − t0)/D) with its exact time derivatives, added to a base level.
struct Blend {
  double base, amplitude, t0, duration;
  void eval(double t, double& x, double& v, double& a) const {
    const double s = (t - t0) / duration;
    x = base + amplitude * Quintic::pos(s);
    v = amplitude * Quintic::vel(s) / duration;
    a = amplitude * Quintic::acc(s) / (duration * duration);
  }
};

class MoveDwell final : public Trajectory {
 public:
  MoveDwell(const TrajectorySpec& s, int n) : s_(s), n_(n), period_(2.0 * (s.move_time + s.dwell_time)) {}
  int dof() const override { return n_; }
  void sample(double t, DesiredSample& out) const override {
    // Before t = 0 the arm rests at the start; afterwards the 4-phase cycle repeats.
    const double tau = t <= 0.0 ? 0.0 : std::fmod(t, period_);
    const double m = s_.move_time, d = s_.dwell_time, A = s_.amplitude;
    double x = 0.0, v = 0.0, a = 0.0;
    if (tau < m) {
      Blend{0.0, A, 0.0, m}.eval(tau, x, v, a);
    } else if (tau < m + d) {
      x = A;
    } else if (tau < 2.0 * m + d) {
      Blend{A, -A, m + d, m}.eval(tau, x, v, a);
    }
    fill(out, n_, x, v, a);
  }

 private:
  TrajectorySpec s_;
  int n_;
  double period_;
};

class Regulation final : public Trajectory {
 public:
  Regulation(const TrajectorySpec& s, int n) : s_(s), n_(n) {}
  int dof() const override { return n_; }
  void sample(double t, DesiredSample& out) const override {
    double x = 0.0, v = 0.0, a = 0.0;
    Blend{0.0, s_.amplitude, 0.0, s_.move_time}.eval(t, x, v, a);
    fill(out, n_, x, v, a);
  }

 private:
  TrajectorySpec s_;
  int n_;
};

class SinusoidTraj final : public Trajectory {
 public:
  SinusoidTraj(const TrajectorySpec& s, int n)
      : s_(s), n_(n), w_(2.0 * std::numbers::pi * s.frequency) {}
  int dof() const override { return n_; }
  void sample(double t, DesiredSample& out) const override {
    const double arg = w_ * t + s_.phase;
    const double sn = std::sin(arg), cs = std::cos(arg);
    fill(out, n_, s_.offset + s_.amplitude * sn, s_.amplitude * w_ * cs,
         -s_.amplitude * w_ * w_ * sn);
  }

 private:
  TrajectorySpec s_;
  int n_;
  double w_;
};

}  // namespace

std::string to_string(TrajectorySpec::Kind k) {
  switch (k) {
    case TrajectorySpec::Kind::MoveDwell: return "move_dwell";
    case TrajectorySpec::Kind::Regulation: return "regulation";
    case TrajectorySpec::Kind::Sinusoid: return "sinusoid";
  }
  return "unknown";
}

double Quintic::pos(double s) {
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return 1.0;
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

double Quintic::vel(double s) {
  if (s <= 0.0 || s >= 1.0) return 0.0;
  return s * s * (30.0 + s * (-60.0 + 30.0 * s));
}

double Quintic::acc(double s) {
  if (s <= 0.0 || s >= 1.0) return 0.0;
  return s * (60.0 + s * (-180.0 + 120.0 * s));
}

std::unique_ptr<Trajectory> make_trajectory(const TrajectorySpec& spec, int n) {
  if (n < 1 || n > kMaxJoints) bad("dof", n, "must be in [1, kMaxJoints]");
  if (!std::isfinite(spec.amplitude)) bad("amplitude", spec.amplitude, "must be finite");
  switch (spec.kind) {
    case TrajectorySpec::Kind::MoveDwell:
      if (!(spec.move_time > 0.0) || !std::isfinite(spec.move_time))
        bad("move_time", spec.move_time, "must be > 0");
      if (!(spec.dwell_time >= 0.0) || !std::isfinite(spec.dwell_time))
        bad("dwell_time", spec.dwell_time, "must be >= 0");
      return std::make_unique<MoveDwell>(spec, n);
    case TrajectorySpec::Kind::Regulation:
      if (!(spec.move_time > 0.0) || !std::isfinite(spec.move_time))
        bad("move_time", spec.move_time, "must be > 0");
      return std::make_unique<Regulation>(spec, n);
    case TrajectorySpec::Kind::Sinusoid:
      if (!(spec.frequency >= 0.0) || !std::isfinite(spec.frequency))
        bad("frequency", spec.frequency, "must be >= 0");
      if (!std::isfinite(spec.phase)) bad("phase", spec.phase, "must be finite");
      if (!std::isfinite(spec.offset)) bad("offset", spec.offset, "must be finite");
      return std::make_unique<SinusoidTraj>(spec, n);
  }
  throw std::invalid_argument("TrajectorySpec: unknown kind");
}

DcalTable build_dcal_table(const Trajectory& traj, const model::ArmModel& arm, double period,
                           double duration, std::uint32_t id) {
  if (!(period > 0.0) || !std::isfinite(period)) bad("period", period, "must be > 0");
  if (!(duration >= 0.0) || !std::isfinite(duration)) bad("duration", duration, "must be >= 0");
  if (traj.dof() != arm.dof()) {
    throw std::invalid_argument("build_dcal_table: trajectory has " + std::to_string(traj.dof()) +
                                " joints, arm '" + arm.name() + "' has " + std::to_string(arm.dof()));
  }
  DcalTable table;
  table.id = id;
  table.period = period;
  table.n = arm.dof();
  table.r = arm.param_count();
  const auto steps = static_cast<std::size_t>(std::llround(duration / period));
  table.rows.resize(steps);
  for (std::size_t k = 0; k < steps; ++k) dcal_row(traj, arm, period, k, table.rows[k]);
  return table;
}

void dcal_row(const Trajectory& traj, const model::ArmModel& arm, double period, std::size_t k,
              TableRow& row) {
  // t = k·period (not an accumulated sum), so row k is exactly the sample the loop asks for.
  DesiredSample s;
  row.t = static_cast<double>(k) * period;
  traj.sample(row.t, s);
  row.xd = s.xd;
  row.vd = s.vd;
  row.ad = s.ad;
  arm.desired_regressor(row.xd, row.vd, row.ad, row.Wd);
}

}  // namespace dcalnet::trajectory
