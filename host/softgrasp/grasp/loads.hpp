#pragma once
// Load sets: the inner max of proposal eq. 3.4 ranges over these.
//
// A load is the external wrench w = (F, T) acting on the object, torque about the object
// frame's origin (T = c x F for a force F applied at point c). Families:
//   gravity:       F = m g d for d on the unit sphere (the object's weight in every orientation
//                  of the object relative to gravity), applied at the centre of mass c.
//   acceleration:  d'Alembert loads of bounded rigid accelerations: F = -m a, T = -I alpha
//                  (about c, slow rotation: no gyroscopic term) for |a| = a_max along each
//                  sampled direction, and |alpha| = alpha_max likewise, optionally added to the
//                  weight along a fixed gravity direction ("shaking" a held fruit).
//   pull:          a force of given magnitude along a unit direction at a point (a detachment
//                  pull at the stem).
//   explicit:      a given wrench.
// Because the optimal linf value is convex and positively homogeneous in w (a least max-norm
// over the f in the friction cones with G f = w), its worst case over a ball of loads lies on
// the sphere: sampling the sphere's directions near-uniformly is how the families are discretised.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "softgrasp/geometry/sphere_directions.hpp"  // the load families' directions
#include "softgrasp/grasp/force_problem.hpp"

namespace softgrasp {

struct LoadCase {
  std::string label;            ///< human-readable ("gravity[12]", "pull", "wrench[0]")
  Vector6d w_B = Vector6d::Zero();  ///< external wrench on the object [N, N m]
};

inline constexpr double kStandardGravity_m_s2 = 9.80665;

/// Wrench of force F_N applied at point c_B_m.
Vector6d wrench_of_force(const Eigen::Vector3d& F_N, const Eigen::Vector3d& c_B_m);

/// The object's weight in `n_directions` orientations.
std::vector<LoadCase> gravity_loads(double mass_kg, double g_m_s2, int n_directions,
                                    const Eigen::Vector3d& com_B_m);

struct AccelerationFamily {
  double mass_kg = 0;
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();  ///< about the centre of mass
  Eigen::Vector3d com_B_m = Eigen::Vector3d::Zero();
  double linear_m_s2 = 0;       ///< bound on |a|
  double angular_rad_s2 = 0;    ///< bound on |alpha|
  int n_directions = 26;        ///< per sphere (linear, and angular when > 0)
  bool with_gravity = true;     ///< add the weight along gravity_dir_B
  Eigen::Vector3d gravity_dir_B{0, 0, -1};
  double g_m_s2 = kStandardGravity_m_s2;
};

/// Linear x angular direction pairs (n, or n*n when both bounds are > 0) of d'Alembert loads.
std::vector<LoadCase> acceleration_loads(const AccelerationFamily& fam);

}  // namespace softgrasp
