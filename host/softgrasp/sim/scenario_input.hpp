#pragma once
// The `softgrasp sim` scenario file (YAML or JSON): a hand, an object, where it starts and where
// the controller should bring it, the contact law, the controller's gains, and how long to run.
//
//   hand: {preset: proposal_llr_2f}        # or a hand description (hand_input.hpp), or {file: hand.yaml}
//   fingertip: {radius_m: 0.0125, material: {G_Pa: 6e5, nu: 0.4}}   # optional: every tip (eval schema)
//   object:                                # eval schema (preset, superquadric, mesh or composite; material, mass_kg, mu)
//     preset: proposal_ellipsoid
//   initial:
//     object: {position_m: [0, 0.2, 0.1], rpy_rad: [0, 0, 0], velocity_m_s: [0,0,0], angular_velocity_rad_s: [0,0,0]}
//     q: [[0, 0, 0], [0, 0, 0]]            # per finger; default: the hand's home (folded)
//   target: {position_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
//   contact: {mu: 0.5, relaxation_time_s: 0.002, torsion_viscosity: 0.01}
//   controller:                            # the proposal's grip controller, A.9-A.13, A.19
//     penetration_m: 0.3                   # delta_pen of A.9
//     kp_grasp: [5, 5, 5]                  # Table A.1 (a number means the same on every axis)
//     kd_grasp: [1, 1, 1]
//     kp_pos: [10, 10, 10]
//     kd_pos: [2, 2, 2]
//     engage: {gain_per_m: 2.0e3, radius_m: 5.0e-3}   # A.19's a; engaged within rho of the nominal point
//     contacts: [{point_m: [0.05, 0, 0]}, {surface: [0, 3.14159]}]   # nominal points r_i (object frame)
//   gravity_m_s2: [0, 0, 0]                # Table A.1: g = 0
//   duration_s: 5
//   output_dt_s: 0.005
//   integrator: {method: adaptive, tolerance_m: 1e-6, max_step_s: 0.005}   # or {method: fixed, dt_s: 1e-4}
//                                          # tolerance_m: accuracy.hpp; or rtol (relative, no stated accuracy)
//
// Default nominal contacts: for each finger the surface point on the ray from the object's
// centre (at the target pose) towards the finger's base. Every check throws InputError naming
// the field ("controller.kp_pos[1]").

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/sim/accuracy.hpp"
#include "softgrasp/sim/controller.hpp"
#include "softgrasp/sim/integrator.hpp"
#include "softgrasp/sim/simulator.hpp"

namespace softgrasp {

struct Scenario {
  std::string hand_name, object_name;
  SimModel model;
  GripControllerParams grip;
  RigidBodyState initial_object;
  std::vector<Eigen::VectorXd> q0, qd0;
  double duration_s = 5.0;
  double output_dt_s = 0.005;
  /// integrator.tolerance_m (accuracy.hpp; default kDefaultTolerance_m); 0 when the file gives
  /// rtol instead (the relative control, no stated accuracy).
  double tolerance_m = kDefaultTolerance_m;
  IntegratorSettings integrator;
};

/// Reads a scenario document; `base_dir` resolves a relative `hand.file`.
Scenario read_scenario(const nlohmann::json& doc, const std::string& base_dir);

/// The object of a GraspObject-like description: shape, mass, inertia (uniform solid), material.
/// Throws InputError(field_path) when the mass or the material is unknown.
SimObject sim_object_of(const struct GraspObject& object, const std::string& field_path);

/// Nominal contact on the ray from the centre along dir_B (object frame): point and inward normal.
void ray_contact(const Superquadric& shape, const Eigen::Vector3d& dir_B, Eigen::Vector3d& p_B_m,
                 Eigen::Vector3d& n_in_B);
/// The same on any surface: a superquadric as above; otherwise the crossing of the ray from the
/// object's origin (a mesh's or composite's centroid, inside a star-shaped solid) found by
/// bisection on the sign of the signed distance over [0, 2 extent] (60 halvings: to round-off),
/// the normal that of Surface::point_at there.
void ray_contact(const Surface& surface, const Eigen::Vector3d& dir_B, Eigen::Vector3d& p_B_m,
                 Eigen::Vector3d& n_in_B);

}  // namespace softgrasp
