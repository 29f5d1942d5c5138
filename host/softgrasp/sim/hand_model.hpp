#pragma once
// The multifingered hand as a set of independent serial chains (proposal appendix A.1: each
// finger a chain of joints from a base fixed in the world/palm frame to a hemispherical tip).
// A const model; the dynamics workspace lives in chain_dynamics.hpp (Pinocchio model/data split).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "softgrasp/contact/material.hpp"

namespace softgrasp {

enum class JointType { kRevolute, kPrismatic };

/// "revolute" / "prismatic".
const char* joint_type_name(JointType type);

/// One joint and the link it moves (its child link).
struct JointModel {
  std::string name;
  JointType type = JointType::kRevolute;
  /// Joint frame in the parent link frame (in the finger base frame for joint 0), at q = 0.
  Eigen::Isometry3d X_parent_joint = Eigen::Isometry3d::Identity();
  /// Unit axis in the joint frame: rotation axis (revolute) or translation direction (prismatic).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double q_min = -1.0;  ///< lower limit [rad or m]
  double q_max = 1.0;   ///< upper limit [rad or m]
  double damping = 0.0; ///< viscous joint friction [N*m*s/rad or N*s/m]
  /// Reflected actuator inertia (armature) [kg m^2 or kg]: a geared motor's rotor inertia times
  /// the gear ratio squared, J_r N^2, felt at the joint as an extra diagonal term of M(q)
  /// (Featherstone RBDA 9.5); 0 for an unactuated or direct joint.
  double armature = 0.0;
  double mass_kg = 0.0; ///< mass of the child link [kg]
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();               ///< child COM in the child (joint) frame [m]
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();      ///< child inertia about its COM, child frame [kg m^2]
  double q_home = 0.0;  ///< folded / initial position [rad or m]
};

/// The hemispherical fingertip at the end of the last link (proposal 3.5.2).
struct FingertipModel {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< hemisphere centre in the last link frame [m]
  double radius_m = 0.0125;                             ///< [m]
  ElasticMaterial material{};                           ///< tip material (contact/material.hpp)
};

struct FingerModel {
  std::string name;
  Eigen::Isometry3d X_world_base = Eigen::Isometry3d::Identity();  ///< finger base frame in world
  std::vector<JointModel> joints;
  FingertipModel tip;

  int dofs() const { return static_cast<int>(joints.size()); }
};

struct HandModel {
  std::string name;
  std::vector<FingerModel> fingers;

  /// Total number of joints over all fingers.
  int dofs() const;
  /// Index of the finger's first joint in the hand's stacked joint vector (fingers in order).
  int joint_offset(int finger) const;
  /// Stacked q_home of every finger.
  Eigen::VectorXd q_home() const;
};

/// Rotation from roll-pitch-yaw (URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll)).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy_rad);
/// Inverse of rotation_from_rpy (pitch in [-pi/2, pi/2]).
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);
/// Pose from a position and roll-pitch-yaw.
Eigen::Isometry3d make_pose(const Eigen::Vector3d& position_m, const Eigen::Vector3d& rpy_rad);

/// Checks the model; throws InputError(field, msg) with the field named as in the hand file
/// ("fingers[1].joints[0].axis"): empty hand or finger, duplicate names, non-finite pose,
/// non-unit axis (|norm - 1| > 1e-6), q_min > q_max, q_home outside the limits, negative
/// damping, mass <= 0 (every link must carry mass so that M(q) is positive definite), inertia
/// not symmetric positive definite or violating the triangle inequality, radius <= 0, bad tip
/// material.
void validate(const HandModel& hand);
/// Same, with every field name prefixed by `field_prefix` ("hand." when read from a file).
void validate(const HandModel& hand, const std::string& field_prefix);

}  // namespace softgrasp
