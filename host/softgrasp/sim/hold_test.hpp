#pragma once
// Dynamic validation of a plan (`softgrasp sim --hold PLAN.json`): the planned grasp is built in
// the simulator with THE PLAN'S HAND at THE PLAN'S SETPOINTS, each load of the plan's set is
// applied in turn (ramped), and the object is seen to stay put, or not; beside it the compliant
// response's prediction for the same hand and setpoints (grasp/hold_prediction.hpp), so that one
// verdict runs from plan to hardware (issue 15).
//
// The hand: a plan's contacts need not be reachable by any particular hand, so the hold test
// uses a hand of free Cartesian fingertips: per contact three prismatic joints along the
// contact's frame (push direction n, tangents t, o: sim/tip_servo.hpp) from a base at the planned
// contact pushed out along its normal, carrying the planned fingertip (radius, material). The
// fingers are the plan's `input.hand` (io/hand_input.hpp; default preset sim_cartesian, 2e4 N/m
// on every axis), driven at the setpoints P0_i = `input.contacts[i].preload_N`, or the plan's
// `contacts[i].planned_normal_force_N` when the input gives none:
//   position finger  every axis a joint PD servo, kp = the finger's normal_N_per_m along n and
//                    tangential_N_per_m along t, o; the tip placed at the Hertz approach of P0
//                    (the plan's penetration_setpoint_m) with the normal reference offset by
//                    P0 / kp, so that P0 is reached at that penetration (A.3: delta = R - |c - p|).
//                    A stiff finger (.inf) is a servo of stiff_servo_N_per_m (1e6 N/m): 50-500 x
//                    the contacts' stiffness (3 P / (2 delta) ~ 2e3-2e4 N/m at 1-10 N), so it
//                    yields P0/kp ~ 5 um where the contact yields ~1 mm (under 1 % of the
//                    compliance in series), while its mode sqrt(kp / 3 m_link) = 4.1e3 rad/s
//                    keeps Dormand-Prince's stable step at ~0.7 ms, a few times the steps the
//                    contacts already take (the error control finds it).
//   force finger     the normal joint a force source of P0 (kp = 0; damping on the speed
//                    relative to the object, the D term of a force loop), the tangential joints
//                    servos of kp = tangential_N_per_m.
// Damping: kd = 2 zeta sqrt(kp M_a) with M_a the joint's mass (the carriages it moves: 3, 2, 1
// links for n, t, o), on a force axis with the contact's normal stiffness 3 P0 / (2 delta_0)
// for kp. Gravity is off: the weight is one of the plan's loads.
//
// Per load (from the settled, unloaded grasp): the wrench ramps to full over ramp_s and stays
// hold_s; verdict held = object displacement <= max_displacement_m and rotation <=
// max_rotation_rad, no contact lost, and no contact slid (accumulated slip <= max_slip_m):
// HeldCriteria, the compliant response's own thresholds (one source). Peak normal force and
// Hertz peak pressure per contact are compared with the damage limit.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/contact/material.hpp"
#include "softgrasp/grasp/compliant_response.hpp"
#include "softgrasp/grasp/hand_compliance.hpp"
#include "softgrasp/grasp/hold_prediction.hpp"
#include "softgrasp/grasp/loads.hpp"
#include "softgrasp/sim/accuracy.hpp"
#include "softgrasp/sim/simulator.hpp"

namespace softgrasp {

struct HoldOptions {
  double settle_s = 0.1;          ///< unloaded settling before the loads
  double ramp_s = 0.1;            ///< load ramp
  double hold_s = 0.15;           ///< full load
  double stiff_servo_N_per_m = 1e6;  ///< the servo of a finger the hand calls stiff (.inf)
  double servo_damping_ratio = 0.7;
  double link_mass_kg = 0.02;     ///< mass of each prismatic carriage
  double standoff_m = 0.05;       ///< base distance beyond the tip along the normal
  double relaxation_time_s = 2e-3;
  double tolerance_m = kDefaultTolerance_m;  ///< the integrator's accuracy (accuracy.hpp), as `softgrasp sim`
  HeldCriteria held;              ///< the verdict (grasp/compliant_response.hpp: one source)
  bool predict = true;            ///< also the compliant response's prediction per load
};

struct HoldContact {
  Eigen::Vector3d p_B_m, n_in_B;   ///< planned point and push direction
  double mu = 0.5;
  double penetration_m = 0;        ///< Hertz approach at the setpoint (plan's penetration_setpoint_m)
  double setpoint_N = 0;           ///< P0: input.contacts[i].preload_N, else planned_normal_force_N
  FingerCompliance finger;         ///< this contact's finger of the plan's hand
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
  HandCompliance hand;             ///< the plan's hand (input.hand; default sim_cartesian)
  bool preload_given = false;      ///< setpoints from input.contacts[].preload_N
  std::vector<double> setpoint_N;  ///< P0 per contact
  ResponseModel response;          ///< the compliant response of the same grasp and hand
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
  long steps = 0;                  ///< accepted integrator steps of this load
};

struct HoldReport {
  bool all_held = false;
  bool all_within_damage = true;
  std::vector<HoldLoadResult> loads;
  double settle_displacement_m = 0;  ///< how far the unloaded grasp moved the object while settling
  std::vector<double> settled_fn_N;  ///< contact forces of the settled, unloaded grasp
  long steps = 0;                    ///< accepted integrator steps over the loads
  bool predicted = false;            ///< prediction below computed (HoldOptions::predict)
  HoldPrediction prediction;         ///< predict_hold(rig.response, rig.setpoint_N, rig.loads)
  int agree = 0;                     ///< loads whose predicted held equals the simulated one
};

/// The compliant response's prediction for the rig's grasp, hand and setpoints.
HoldPrediction predict_rig(const HoldRig& rig);

HoldLoadResult run_hold_load(const HoldRig& rig, const LoadCase& load);
HoldReport run_hold_test(const HoldRig& rig);

nlohmann::json hold_report_json(const HoldRig& rig, const HoldReport& r);
std::string hold_report_table(const HoldRig& rig, const HoldReport& r);

}  // namespace softgrasp
