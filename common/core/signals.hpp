#pragma once
// Signals that cross the controller/plant boundary (ros2_control style: the hardware side and the
// controller side meet only here).
#include "core/types.hpp"

namespace dcalnet {

/// What the controller sees at a control instant: measured (possibly disturbed) joint state.
struct Measurement {
  double t = 0.0;  ///< plant time [s]
  Vec xp;          ///< measured positions x_p [rad]
  Vec xv;          ///< measured velocities x_v [rad/s]
};

/// One desired sample with its precomputed regressor: a row of the DCAL table.
/// W_d = W(x_d, ẋ_d, ẋ_d, ẍ_d) (50) is known before the run; ECAL ignores it.
struct TableRow {
  double t = 0.0;
  Vec xd;        ///< x_d
  Vec vd;        ///< ẋ_d
  Vec ad;        ///< ẍ_d
  Regressor Wd;  ///< W_d, n×r
};

}  // namespace dcalnet
