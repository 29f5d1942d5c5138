#include "softgrasp/sim/hand_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <set>
#include <sstream>

#include "softgrasp/common/error.hpp"

namespace softgrasp {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

bool finite_pose(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

/// A pose's rotation must be orthonormal with determinant +1 (poses built in code can be wrong).
bool proper_rotation(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9 && std::fabs(R.determinant() - 1.0) < 1e-9;
}

void check_pose(const Eigen::Isometry3d& X, const std::string& field) {
  if (!finite_pose(X)) throw InputError(field, "pose has non-finite entries");
  if (!proper_rotation(X.linear()))
    throw InputError(field, "rotation is not orthonormal with determinant +1 (give it as rpy_rad)");
}

void check_link(const JointModel& j, const std::string& at) {
  if (!(std::isfinite(j.mass_kg) && j.mass_kg > 0))
    throw InputError(at + ".mass_kg", "must be > 0, got " + num(j.mass_kg) +
                                          " (every link carries mass, so that the mass matrix is positive definite)");
  if (!j.com_m.allFinite()) throw InputError(at + ".com_m", "non-finite entries");
  const Eigen::Matrix3d& I = j.inertia_kg_m2;
  if (!I.allFinite()) throw InputError(at + ".inertia_kg_m2", "non-finite entries");
  if ((I - I.transpose()).norm() > 1e-12 * (1.0 + I.norm()))
    throw InputError(at + ".inertia_kg_m2", "inertia matrix is not symmetric");
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(ev[0] > 0))
    throw InputError(at + ".inertia_kg_m2", "inertia about the centre of mass must be positive definite, smallest "
                                            "principal moment is " + num(ev[0]) + " kg*m^2");
  // A rigid body's principal moments obey the triangle inequality I1 + I2 >= I3.
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9))
    throw InputError(at + ".inertia_kg_m2", "principal moments " + num(ev[0]) + ", " + num(ev[1]) + ", " +
                                            num(ev[2]) + " violate the triangle inequality I1 + I2 >= I3 "
                                            "(no rigid body has them)");
}

}  // namespace

const char* joint_type_name(JointType type) { return type == JointType::kPrismatic ? "prismatic" : "revolute"; }

int HandModel::dofs() const {
  int n = 0;
  for (const FingerModel& f : fingers) n += f.dofs();
  return n;
}

int HandModel::joint_offset(int finger) const {
  if (finger < 0 || finger > static_cast<int>(fingers.size()))
    throw std::out_of_range("HandModel::joint_offset: finger index " + std::to_string(finger) + " of " +
                            std::to_string(fingers.size()));
  int n = 0;
  for (int i = 0; i < finger; ++i) n += fingers[static_cast<size_t>(i)].dofs();
  return n;
}

Eigen::VectorXd HandModel::q_home() const {
  Eigen::VectorXd q(dofs());
  int k = 0;
  for (const FingerModel& f : fingers)
    for (const JointModel& j : f.joints) q[k++] = j.q_home;
  return q;
}

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad[2], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, (R(0,0), R(1,0)) = cos p (cos y, sin y). Pitch by
  // atan2 (asin loses half the digits near +-pi/2); yaw from the first column (any value at
  // gimbal lock); roll from what is left, Rx(r) = Ry(p)^T Rz(y)^T R, so that the three always
  // reproduce R to rounding even where yaw and roll are ill-conditioned.
  const double p = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double y = std::atan2(R(1, 0), R(0, 0));  // atan2(0, 0) = 0 exactly at the lock
  const Eigen::Matrix3d Rx = (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY())).toRotationMatrix().transpose() * R;
  return {std::atan2(Rx(2, 1), Rx(1, 1)), p, y};
}

Eigen::Isometry3d make_pose(const Eigen::Vector3d& position_m, const Eigen::Vector3d& rpy_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rotation_from_rpy(rpy_rad);
  X.translation() = position_m;
  return X;
}

void validate(const HandModel& hand) { validate(hand, ""); }

void validate(const HandModel& hand, const std::string& prefix) {
  if (hand.fingers.empty()) throw InputError(prefix + "fingers", "a hand needs at least one finger");
  std::set<std::string> finger_names;
  for (size_t i = 0; i < hand.fingers.size(); ++i) {
    const FingerModel& f = hand.fingers[i];
    const std::string at = prefix + "fingers[" + std::to_string(i) + "]";
    if (f.name.empty()) throw InputError(at + ".name", "a finger needs a name");
    if (!finger_names.insert(f.name).second)
      throw InputError(at + ".name", "duplicate finger name '" + f.name + "' (names must be unique)");
    check_pose(f.X_world_base, at + ".base");
    if (f.joints.empty()) throw InputError(at + ".joints", "finger '" + f.name + "' needs at least one joint");
    std::set<std::string> joint_names;
    for (size_t k = 0; k < f.joints.size(); ++k) {
      const JointModel& j = f.joints[k];
      const std::string jat = at + ".joints[" + std::to_string(k) + "]";
      if (j.name.empty()) throw InputError(jat + ".name", "a joint needs a name");
      if (!joint_names.insert(j.name).second)
        throw InputError(jat + ".name", "duplicate joint name '" + j.name + "' in finger '" + f.name + "'");
      if (j.type != JointType::kRevolute && j.type != JointType::kPrismatic)
        throw InputError(jat + ".type", "unknown joint type (expected revolute or prismatic)");
      check_pose(j.X_parent_joint, jat + ".origin");
      if (!j.axis.allFinite() || std::fabs(j.axis.norm() - 1.0) > 1e-6)
        throw InputError(jat + ".axis", "must be a unit vector, its norm is " + num(j.axis.norm()) +
                                            " (divide it by its norm)");
      if (!std::isfinite(j.q_min) || !std::isfinite(j.q_max))
        throw InputError(jat + ".limits", "limits must be finite numbers");
      if (j.q_min > j.q_max)
        throw InputError(jat + ".limits", "min " + num(j.q_min) + " > max " + num(j.q_max) + " (give [min, max])");
      if (!std::isfinite(j.damping) || j.damping < 0)
        throw InputError(jat + ".damping", "must be >= 0, got " + num(j.damping));
      if (!std::isfinite(j.armature) || j.armature < 0)
        throw InputError(jat + ".armature", "must be >= 0, got " + num(j.armature));
      check_link(j, jat);
      if (!std::isfinite(j.q_home) || j.q_home < j.q_min || j.q_home > j.q_max)
        throw InputError(jat + ".home", "home " + num(j.q_home) + " is outside the limits [" + num(j.q_min) + ", " +
                                            num(j.q_max) + "]");
    }
    const std::string tat = at + ".tip";
    if (!f.tip.center_m.allFinite()) throw InputError(tat + ".center_m", "non-finite entries");
    if (!(f.tip.radius_m > 0) || std::isnan(f.tip.radius_m))
      throw InputError(tat + ".radius_m", "must be > 0, got " + num(f.tip.radius_m));
    const ElasticMaterial& m = f.tip.material;
    if (!(m.E_Pa > 0) || !(m.nu > -1.0 && m.nu < 0.5))
      throw InputError(tat + ".material", "needs E_Pa > 0 (or rigid) and -1 < nu < 0.5, got E_Pa " + num(m.E_Pa) +
                                              ", nu " + num(m.nu));
  }
}

}  // namespace softgrasp
