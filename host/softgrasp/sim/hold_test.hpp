#pragma once
// Dynamic validation of a plan (`softgrasp sim --hold PLAN.json`): the planned grasp is built in
// the simulator, each load of the plan's set is applied in turn (ramped), and the object is seen
// to stay put, or not.
//
// The hand: a plan's contacts need not be reachable by any particular hand, so the hold test
// uses a hand of free Cartesian fingertips: per contact, three prismatic joints (world x, y, z)
// from a base at the planned contact pushed out along its normal, carrying the planned fingertip
// (radius, material). The tips are placed so that each penetrates the object by the plan's
// penetration_setpoint_m and are held there by stiff joint PD servos (a position-controlled hand,
// as the firmware commands penetration setpoints), the servo reference offset by the planned
// normal force / kp so that the planned force is reached at the planned penetration.
// Gravity is off: the weight is one of the plan's loads.
//
// Per load (from the settled, unloaded grasp): the wrench ramps to full over ramp_s and stays
// hold_s; verdict held = object displacement <= max_displacement_m and rotation <=
// max_rotation_rad, no contact lost, and no contact slid (accumulated slip <= max_slip_m). Peak
// normal force and Hertz peak pressure per contact are compared with the damage limit.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/contact/material.hpp"
#include "softgrasp/grasp/loads.hpp"
#include "softgrasp/sim/simulator.hpp"

namespace softgrasp {

struct HoldOptions {
  double settle_s = 0.1;          ///< unloaded settling before the loads
  double ramp_s = 0.1;            ///< load ramp
  double hold_s = 0.15;           ///< full load
  double servo_kp_N_per_m = 2e4;  ///< Cartesian servo stiffness per axis
  double servo_damping_ratio = 0.7;
  double link_mass_kg = 0.02;     ///< mass of each prismatic carriage
  double standoff_m = 0.05;       ///< base distance beyond the tip along the normal
  double relaxation_time_s = 2e-3;
  double rtol = 1e-5;
  double max_displacement_m = 2e-3;
  double max_rotation_rad = 0.05;
  double max_slip_m = 5e-4;
};

struct HoldContact {
  Eigen::Vector3d p_B_m, n_in_B;   ///< planned point and push direction
  double mu = 0.5;
  double penetration_m = 0;        ///< plan's penetration_setpoint_m
  double planned_fn_N = 0;         ///< plan's planned_normal_force_N
  double fn_limit_N = kInf;        ///< damage limit as a force (pressure and force limits)
};

/// A plan turned into a simulation: the model (Cartesian-fingertip hand + object), the settled
/// grasp to start each trial from, and the loads.
struct HoldRig {
  SimModel model;
  SimData settled;
  std::vector<HoldContact> contacts;
  std::vector<LoadCase> loads;
  DamageLimit damage;
  HoldOptions options;
  RigidBodyState held_pose;        ///< the object after settling
  std::vector<Eigen::Vector3d> held_points_B;  ///< contact points on the object after settling
};

/// Reads a softgrasp-plan/1 document (io/plan_report.hpp) and builds and settles the rig.
/// Throws InputError naming the field when the plan lacks what the test needs.
HoldRig make_hold_rig(const nlohmann::json& plan_doc, const HoldOptions& options);

struct HoldContactResult {
  double peak_fn_N = 0, peak_p0_Pa = 0, fn_limit_N = kInf, slip_m = 0;
  bool lost = false, within_damage = true;
};

struct HoldLoadResult {
  std::string label;
  Vector6d w_B = Vector6d::Zero();
  bool held = false;
  bool within_damage = true;
  double displacement_m = 0, rotation_rad = 0, max_slip_m = 0;
  std::string reason;              ///< why not held (empty when held)
  std::vector<HoldContactResult> contacts;
  IntegrateStatus status = IntegrateStatus::kOk;
};

struct HoldReport {
  bool all_held = false;
  bool all_within_damage = true;
  std::vector<HoldLoadResult> loads;
  double settle_displacement_m = 0;  ///< how far the unloaded grasp moved the object while settling
  std::vector<double> settled_fn_N;  ///< contact forces of the settled, unloaded grasp
  long steps = 0;
};

HoldLoadResult run_hold_load(const HoldRig& rig, const LoadCase& load);
HoldReport run_hold_test(const HoldRig& rig);

nlohmann::json hold_report_json(const HoldRig& rig, const HoldReport& r);
std::string hold_report_table(const HoldRig& rig, const HoldReport& r);

}  // namespace softgrasp
