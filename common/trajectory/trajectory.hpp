#pragma once
// Desired trajectories with exact derivatives, and the DCAL table built from them before a run.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/signals.hpp"
#include "model/arm_model.hpp"

namespace dcalnet::trajectory {

struct DesiredSample {
  Vec xd, vd, ad;  ///< x_d, ẋ_d, ẍ_d
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual int dof() const = 0;
  /// Exact x_d(t), ẋ_d(t), ẍ_d(t).
  virtual void sample(double t, DesiredSample& out) const = 0;
};

/// What a scenario file says about the desired trajectory (same profile on every joint).
struct TrajectorySpec {
  enum class Kind { MoveDwell, Regulation, Sinusoid };
  Kind kind = Kind::MoveDwell;
  // MoveDwell: from 0, move to `amplitude` in `move_time`, dwell `dwell_time`, move back in
  // `move_time`, dwell `dwell_time`; repeated forever (period 2·(move+dwell)).
  // Regulation: one move 0 → amplitude in `move_time`, then hold.
  // Sinusoid: offset + amplitude·sin(2π·frequency·t + phase).
  double amplitude = 1.0;   ///< [rad]
  double move_time = 1.0;   ///< [s]
  double dwell_time = 1.0;  ///< [s]
  double frequency = 0.25;  ///< [Hz] (sinusoid)
  double phase = 0.0;       ///< [rad] (sinusoid)
  double offset = 0.0;      ///< [rad] (sinusoid)
};

std::string to_string(TrajectorySpec::Kind k);  ///< "move_dwell" | "regulation" | "sinusoid"

/// Builds the trajectory of a spec for an arm with n joints.
std::unique_ptr<Trajectory> make_trajectory(const TrajectorySpec& spec, int n);

/// Quintic rest-to-rest blend s ↦ 10s³ − 15s⁴ + 6s⁵ on s = (t − t0)/D clamped to [0, 1].
struct Quintic {
  static double pos(double s);
  static double vel(double s);  ///< d/ds
  static double acc(double s);  ///< d²/ds²
};

/// Every row of a run, computed before the run starts: row k is the desired sample at t = k·period
/// with its W_d. DCAL's online work is a look-up into this.
struct DcalTable {
  std::uint32_t id = 0;  ///< table id/version; a new scenario gets a new id
  double period = 1e-3;  ///< [s]
  int n = 0, r = 0;
  std::vector<TableRow> rows;
};

/// Row k of the table (t = k·period, not an accumulated sum): what build_dcal_table stores, for
/// callers that compute rows on demand instead of holding a long run's table (≈1 kB a row).
void dcal_row(const Trajectory& traj, const model::ArmModel& arm, double period, std::size_t k,
              TableRow& row);

/// Rows k = 0 .. steps−1 with steps = round(duration / period).
DcalTable build_dcal_table(const Trajectory& traj, const model::ArmModel& arm, double period,
                           double duration, std::uint32_t id);

}  // namespace dcalnet::trajectory
