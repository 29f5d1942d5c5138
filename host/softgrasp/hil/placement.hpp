// Where the object sits in the hand for a hardware-in-the-loop run. A plan's contacts are in
// the object frame and need not suit any particular hand; the three-finger hand
// (firmware/core/hand_config.c) has its fingers at azimuth 120 f deg about the palm's z axis,
// each curling toward that axis. So the object is turned until the contacts' plane is parallel
// to the palm (its normal along hand z) and each contact lies at its finger's azimuth:
//   1. n = unit normal of the contacts' plane ((p1 - p0) x (p2 - p0) for three contacts; for
//      two, the direction perpendicular to p1 - p0 closest to the mean push direction's
//      complement, i.e. the one that keeps both push directions in the plane as far as possible);
//   2. for both signs s = +-1: R1 = the smallest rotation taking s n to z;
//   3. for every assignment of contacts to fingers (k! of them): the rotation psi about z that
//      best puts contact i (azimuth phi_i about the axis through the contacts' centroid) at its
//      finger's azimuth a_f = 120 f deg in the least-squares sense on the circle,
//      psi = arg sum_i exp(j (a_f(i) - phi_i)), cost = sum_i (1 - cos(a_f(i) - phi_i - psi));
//   4. the cheapest (sign, assignment) wins; ties go to the smaller permutation index, so the
//      result is deterministic. R = Rz(psi) R1.
// The object centre goes on the palm axis at the given height, shifted so that the contacts'
// centroid is on the axis: p_O = (0, 0, z) - (R c)_xy.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "softgrasp/grasp_plan_t.hpp"

namespace softgrasp::hil {

/// Height of the contacts' centroid above the palm where the three-finger hand's nearly straight
/// fingers reach an apple-sized object's equator [m]: softgrasp-hil's and softgrasp run's default.
constexpr double kDefaultContactHeight_m = 0.14;

struct Placement {
  Eigen::Quaterniond R_HO = Eigen::Quaterniond::Identity();  // object orientation in the hand frame
  Eigen::Vector3d p_HO_m = Eigen::Vector3d::Zero();          // object centre in the hand frame [m]
  std::vector<int> finger_of_contact;   // contact i of the plan -> finger
  std::vector<double> azimuth_error_rad;  // per contact: its azimuth minus its finger's, after R
  double plane_tilt_rad = 0;            // angle between the contacts' plane normal and hand z after R (0 by construction)
  double cost = 0;
};

/// Chooses the placement for contact points / push directions in the object frame (k = 2 or
/// 3; fingers 0..2). z_m: height of the contacts' centroid above the palm. Throws InputError
/// ("contacts") for k outside 2..3 or coincident/collinear points.
Placement place_contacts(const std::vector<Eigen::Vector3d>& points_O, const std::vector<Eigen::Vector3d>& push_O,
                         double z_m);

/// The same for a plan message.
Placement place_plan(const grasp_plan_t& plan, double z_m);

/// The plan with its contacts reordered so that contact f is finger f's (PlanRunner maps
/// contact i to finger i); contacts keep their object-frame numbers.
grasp_plan_t plan_in_finger_order(const grasp_plan_t& plan, const Placement& p);

/// Finger f's azimuth about the palm axis (120 f deg, hand_config.c) [rad].
double finger_azimuth_rad(int f);

}  // namespace softgrasp::hil
