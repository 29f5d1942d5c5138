#include "softgrasp/sim/basin.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace softgrasp {

bool basin_trial(const HoldRig& rig, const Eigen::Vector3d& dir, double J, const BasinOptions& o) {
  const SimModel& m = rig.model;
  SimData d = rig.settled;
  // The impulse: an instantaneous change of the centre's momentum (7..9 are v in the state).
  d.y.segment<3>(7) += dir.normalized() * (J / m.object.body.mass_kg);
  d.ws.fsal_valid = false;
  d.ws.h = 0.0;
  const double t_end = d.t_s + o.settle_s;
  while (d.t_s < t_end) {
    if (advance_to(m, d, std::min(t_end, d.t_s + 0.02)) != IntegrateStatus::kOk) return false;
    const RigidBodyState s = object_state(m, d);
    if ((s.p_W_m - rig.held_pose.p_W_m).norm() > 0.02) return false;  // gone
  }
  const RigidBodyState s = object_state(m, d);
  if ((s.p_W_m - rig.held_pose.p_W_m).norm() > o.return_displacement_m) return false;
  if (rotation_angle_rad(s.q_WB, rig.held_pose.q_WB) > o.return_rotation_rad) return false;
  evaluate(m, d);
  for (size_t i = 0; i < d.contacts.size(); ++i) {
    if (!d.contacts[i].active) return false;
    if ((d.contacts[i].p_B_m - rig.held_points_B[i]).norm() > o.permanent_slip_m) return false;
  }
  return true;
}

BasinReport run_basin(const HoldRig& rig, const BasinOptions& o) {
  std::vector<Eigen::Vector3d> dirs = o.directions;
  if (dirs.empty())
    for (int a = 0; a < 3; ++a)
      for (double s : {1.0, -1.0}) dirs.push_back(s * Eigen::Vector3d::Unit(a));
  BasinReport r;
  for (const Eigen::Vector3d& d : dirs) {
    BasinDirection b;
    b.direction = d.normalized();
    double lo = 0.0, hi = o.initial_N_s;
    // Grow the bracket.
    while (true) {
      ++b.trials;
      if (!basin_trial(rig, b.direction, hi, o)) break;
      lo = hi;
      hi *= 2.0;
      if (hi > o.max_N_s) {
        hi = std::numeric_limits<double>::infinity();
        break;
      }
    }
    if (std::isfinite(hi)) {
      for (int it = 0; it < o.bisections; ++it) {
        const double mid = 0.5 * (lo + hi);
        ++b.trials;
        if (basin_trial(rig, b.direction, mid, o)) lo = mid; else hi = mid;
      }
    }
    b.impulse_N_s = lo;
    b.failed_N_s = hi;
    r.directions.push_back(b);
    if (r.worst < 0 || lo < r.worst_N_s) {
      r.worst = static_cast<int>(r.directions.size()) - 1;
      r.worst_N_s = lo;
    }
  }
  return r;
}

nlohmann::json basin_report_json(const BasinReport& r) {
  using nlohmann::json;
  json dirs = json::array();
  for (const BasinDirection& b : r.directions)
    dirs.push_back({{"direction", {b.direction.x(), b.direction.y(), b.direction.z()}},
                    {"impulse_N_s", b.impulse_N_s},
                    {"failed_N_s", std::isfinite(b.failed_N_s) ? json(b.failed_N_s) : json(nullptr)},
                    {"trials", b.trials}});
  return {{"directions", dirs}, {"worst", r.worst}, {"worst_impulse_N_s", r.worst_N_s}};
}

std::string basin_report_table(const BasinReport& r) {
  std::ostringstream s;
  char buf[256];
  s << "basin of attraction: largest force impulse the grasp recovers from\n";
  std::snprintf(buf, sizeof buf, "%-24s %14s %14s %7s\n", "direction", "returns_N_s", "fails_N_s", "trials");
  s << buf;
  for (const BasinDirection& b : r.directions) {
    char d[64];
    std::snprintf(d, sizeof d, "(%+.3f, %+.3f, %+.3f)", b.direction.x(), b.direction.y(), b.direction.z());
    std::snprintf(buf, sizeof buf, "%-24s %14.5g %14.5g %7d\n", d, b.impulse_N_s, b.failed_N_s, b.trials);
    s << buf;
  }
  if (r.worst >= 0) {
    std::snprintf(buf, sizeof buf, "worst      %.5g N s (direction %d)\n", r.worst_N_s, r.worst);
    s << buf;
  }
  return s.str();
}

}  // namespace softgrasp
