#pragma once
// Basin of attraction of a held grasp (proposal objective 2): along each direction d of a set,
// the largest force impulse J (N s) on the object, applied at the settled grasp as the velocity
// change J d / m of its centre, after which the object comes back to its held pose (within
// return tolerances after settle_s) with every contact still closed and no contact slid for good
// (the contact points on the object back where they were). Found by bisection on J: success at
// J_lo, failure at J_hi, the bracket first grown by doubling from initial_N_s.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/sim/hold_test.hpp"

namespace softgrasp {

struct BasinOptions {
  std::vector<Eigen::Vector3d> directions;  ///< empty: +-x, +-y, +-z
  double settle_s = 0.3;                    ///< time allowed to come back
  double initial_N_s = 0.005;
  double max_N_s = 20.0;
  int bisections = 7;                       ///< bracket width J_hi / 2^7
  double return_displacement_m = 5e-4;
  double return_rotation_rad = 0.01;
  double permanent_slip_m = 5e-4;           ///< contact point drift on the object counted as slipped for good
};

struct BasinDirection {
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double impulse_N_s = 0;      ///< largest impulse that returns (J_lo)
  double failed_N_s = 0;       ///< smallest that did not (J_hi; inf if none up to max_N_s)
  int trials = 0;
};

struct BasinReport {
  std::vector<BasinDirection> directions;
  int worst = -1;              ///< index of the smallest impulse
  double worst_N_s = 0;
};

/// One trial: true when the grasp recovers from impulse J along unit d.
bool basin_trial(const HoldRig& rig, const Eigen::Vector3d& d, double J_N_s, const BasinOptions& o);

BasinReport run_basin(const HoldRig& rig, const BasinOptions& o);

nlohmann::json basin_report_json(const BasinReport& r);
std::string basin_report_table(const BasinReport& r);

}  // namespace softgrasp
