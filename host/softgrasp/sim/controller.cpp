#include "softgrasp/sim/controller.hpp"

#include <cmath>
#include <stdexcept>

namespace softgrasp {

GripController::GripController(GripControllerParams p) : p_(std::move(p)) {
  const size_t k = p_.r_B_m.size();
  if (p_.n_in_B.size() != k || p_.tip_radius_m.size() != k)
    throw std::invalid_argument("GripController: one nominal contact point, normal and tip radius per finger");
  for (auto& n : p_.n_in_B) n.normalize();
  latched_.assign(k, false);
  if (p_.latch_contact && !p_.engage_on_surface)
    throw std::invalid_argument("GripController: latch_contact needs engage_on_surface (the object's shape)");
  if (p_.latch_contact && !p_.latch_position && p_.r_pos_B_m.empty()) p_.r_pos_B_m = p_.r_B_m;
  if (!p_.r_pos_B_m.empty() && p_.r_pos_B_m.size() != k)
    throw std::invalid_argument("GripController: one position-control point per finger");
}

GripTerms grip_terms(const GripControllerParams& p, int i, const RigidBodyState& obj, const FingerSensing& f) {
  const Eigen::Matrix3d R0 = obj.q_WB.toRotationMatrix();
  const Eigen::Vector3d rho = R0 * p.r_B_m[i];
  const Eigen::Vector3d cp = rho + obj.p_W_m;                 // A.1: cp = R0 r + d0
  const Eigen::Vector3d cp_v = obj.v_W_m_s + obj.w_W_rad_s.cross(rho);
  const Eigen::Vector3d n = R0 * p.n_in_B[i];                 // cp_n (inward)
  const Eigen::Vector3d n_dot = obj.w_W_rad_s.cross(n);
  const double R = p.tip_radius_m[i];
  // The tip's leading point along cp_n and its velocity (rigid tip, turning with the last link).
  const Eigen::Vector3d ft = f.tip_W_m + R * n;
  const Eigen::Vector3d ft_v = f.tip_v_W_m_s + R * n_dot;
  GripTerms g;
  double x = p.engage_radius_m - (ft - cp).norm();
  if (p.engage_on_surface) {
    // Gap of the tip to the surface along the ray from the centre (F(t q) = t^(2/e1) F(q)): an
    // estimate that is exact at the surface, cheap enough for every evaluation.
    const Eigen::Vector3d c_B = R0.transpose() * (f.tip_W_m - obj.p_W_m);
    const double r = c_B.norm();
    double gap = -1.0;
    if (p.surface) {
      gap = p.surface->closest(c_B).signed_distance_m;  // no radial scaling law: the exact distance
    } else if (r > 0.0) {
      double scale_to_surface = 0.0;  // F^(-e1/2): the factor that brings c_B radially onto the surface
      if (p.shape.e1 == 1.0 && p.shape.e2 == 1.0)
        scale_to_surface = 1.0 / c_B.cwiseQuotient(p.shape.semi_axes_m).norm();  // ellipsoid: F = |c / abc|^2
      else
        scale_to_surface = std::pow(inside_outside(p.shape, c_B), -0.5 * p.shape.e1);
      gap = r * (1.0 - scale_to_surface);
    }
    x = p.engage_radius_m - (gap - R);
  }
  g.engage = smooth_step(x, p.engage_gain_per_m);  // A.19
  const double pen = p.penetration_approach_m < 0.0
                         ? p.penetration_m
                         : p.penetration_approach_m + g.engage * (p.penetration_m - p.penetration_approach_m);
  const Eigen::Vector3d e = cp + pen * n - ft;                      // A.9
  const Eigen::Vector3d e_dot = cp_v + pen * n_dot - ft_v;
  g.grasp_N = p.kp_grasp.cwiseProduct(e) + p.kd_grasp.cwiseProduct(e_dot);     // A.10
  const Eigen::Vector3d& r_pos = p.r_pos_B_m.empty() ? p.r_B_m[i] : p.r_pos_B_m[i];
  const Eigen::Vector3d rho_pos = R0 * r_pos;
  const Eigen::Vector3d cp_pos = rho_pos + obj.p_W_m;
  const Eigen::Vector3d cp_pos_v = obj.v_W_m_s + obj.w_W_rad_s.cross(rho_pos);
  const Eigen::Vector3d cp_des = p.target_q_WB.toRotationMatrix() * r_pos + p.target_p_W_m;
  const Eigen::Vector3d ep = cp_des - cp_pos;                                   // A.11
  g.pos_N = p.kp_pos.cwiseProduct(ep) - p.kd_pos.cwiseProduct(cp_pos_v);       // A.12 (cp_des fixed)
  return g;
}

void GripController::compute(const ControlInput& in, ControlOutput& out) {
  const size_t k = in.fingers.size();
  if (k != p_.r_B_m.size()) throw std::invalid_argument("GripController: finger count differs from the hand's");
  out.tau.resize(k);
  out.channels.resize(7 * k);
  for (size_t i = 0; i < k; ++i) {
    const FingerSensing& f = in.fingers[i];
    const GripTerms g = grip_terms(p_, static_cast<int>(i), in.object, f);
    const Eigen::Vector3d F = g.grasp_N + g.engage * g.pos_N;                   // A.13
    out.tau[i].resize(f.J_W.cols());
    out.tau[i].noalias() = f.J_W.topRows<3>().transpose() * F;                 // A.17
    for (int j = 0; j < 3; ++j) {
      out.channels[7 * i + j] = g.grasp_N[j];
      out.channels[7 * i + 3 + j] = g.engage * g.pos_N[j];
    }
    out.channels[7 * i + 6] = g.engage;
  }
}

bool GripController::events_armed() const {
  if (!p_.latch_contact) return false;
  for (bool l : latched_)
    if (!l) return true;
  return false;
}

void GripController::event_values(const ControlInput& in, double* g) const {
  for (size_t i = 0; i < latched_.size(); ++i)
    g[i] = latched_[i] ? -1.0 : grip_terms(p_, static_cast<int>(i), in.object, in.fingers.at(i)).engage - 0.5;
}

void GripController::on_event(int j, const ControlInput& in) {
  const size_t i = static_cast<size_t>(j);
  if (!p_.latch_contact || i >= latched_.size() || latched_[i]) return;
  const Eigen::Matrix3d R0 = in.object.q_WB.toRotationMatrix();
  const Eigen::Vector3d c_B = R0.transpose() * (in.fingers.at(i).tip_W_m - in.object.p_W_m);
  const ClosestPoint c = p_.surface ? p_.surface->closest(c_B) : closest_point(p_.shape, c_B);
  p_.r_B_m[i] = c.p_B_m;
  if (p_.latch_normal) p_.n_in_B[i] = -c.n_B;
  latched_[i] = true;
}

std::vector<std::string> GripController::channel_names() const {
  std::vector<std::string> names;
  const char* ax[3] = {"x", "y", "z"};
  for (size_t i = 0; i < p_.r_B_m.size(); ++i) {
    const std::string f = "finger" + std::to_string(i);
    for (int j = 0; j < 3; ++j) names.push_back(f + "_grasp_f" + ax[j] + "_N");
    for (int j = 0; j < 3; ++j) names.push_back(f + "_pos_f" + ax[j] + "_N");
    names.push_back(f + "_engage");
  }
  return names;
}

JointPdController::JointPdController(std::vector<Eigen::VectorXd> q_ref, std::vector<Eigen::VectorXd> kp,
                                     std::vector<Eigen::VectorXd> kd, std::vector<Eigen::VectorXd> tau_ff)
    : q_ref_(std::move(q_ref)), kp_(std::move(kp)), kd_(std::move(kd)), ff_(std::move(tau_ff)) {
  if (kp_.size() != q_ref_.size() || kd_.size() != q_ref_.size() || (!ff_.empty() && ff_.size() != q_ref_.size()))
    throw std::invalid_argument("JointPdController: one reference, gain and feed-forward vector per finger");
}

void JointPdController::compute(const ControlInput& in, ControlOutput& out) {
  if (in.fingers.size() != q_ref_.size()) throw std::invalid_argument("JointPdController: finger count differs");
  out.tau.resize(q_ref_.size());
  out.channels.clear();
  for (size_t i = 0; i < q_ref_.size(); ++i) {
    out.tau[i] = kp_[i].cwiseProduct(q_ref_[i] - in.fingers[i].q) - kd_[i].cwiseProduct(in.fingers[i].qd);
    if (!ff_.empty()) out.tau[i] += ff_[i];
  }
}

void ZeroController::compute(const ControlInput& in, ControlOutput& out) {
  out.tau.resize(in.fingers.size());
  for (size_t i = 0; i < in.fingers.size(); ++i) out.tau[i] = Eigen::VectorXd::Zero(in.fingers[i].q.size());
  out.channels.clear();
}

}  // namespace softgrasp
