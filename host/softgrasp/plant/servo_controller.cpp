#include "softgrasp/plant/servo_controller.hpp"

#include <stdexcept>
#include <string>

namespace softgrasp::plant {

namespace {
// The firmware's constant, as the firmware holds it (a float), so both sides round alike.
const double kRadPerUnit = static_cast<double>(SG_AX_RAD_PER_UNIT);
}  // namespace

double servo_units_of(const ServoJointMap& m, double q_rad) { return m.zero_units + m.sign * q_rad / kRadPerUnit; }
double servo_speed_of(const ServoJointMap& m, double qd_rad_s) { return m.sign * qd_rad_s / kRadPerUnit; }
double joint_angle_of(const ServoJointMap& m, double units) { return m.sign * (units - m.zero_units) * kRadPerUnit; }

ServoController::ServoController(std::vector<std::vector<Ax12Servo*>> servos, std::vector<std::vector<ServoJointMap>> maps)
    : servos_(std::move(servos)), maps_(std::move(maps)) {
  if (servos_.size() != maps_.size()) throw std::invalid_argument("ServoController: one servo list and one map list per finger");
  for (size_t f = 0; f < servos_.size(); ++f) {
    if (servos_[f].size() != maps_[f].size())
      throw std::invalid_argument("ServoController: finger " + std::to_string(f) + " has " +
                                  std::to_string(servos_[f].size()) + " servos but " + std::to_string(maps_[f].size()) + " maps");
    for (size_t j = 0; j < servos_[f].size(); ++j) {
      if (!servos_[f][j]) throw std::invalid_argument("ServoController: no servo for finger " + std::to_string(f) + " joint " + std::to_string(j));
      if (maps_[f][j].sign != 1 && maps_[f][j].sign != -1)
        throw std::invalid_argument("ServoController: sign of finger " + std::to_string(f) + " joint " + std::to_string(j) + " must be +1 or -1");
    }
  }
}

void ServoController::compute(const ControlInput& in, ControlOutput& out) {
  const size_t k = servos_.size();
  if (in.fingers.size() != k) throw std::invalid_argument("ServoController: the hand has " + std::to_string(in.fingers.size()) + " fingers, the controller " + std::to_string(k));
  out.tau.resize(k);
  out.channels.clear();
  for (size_t f = 0; f < k; ++f) {
    const FingerSensing& s = in.fingers[f];
    const size_t n = servos_[f].size();
    if (static_cast<size_t>(s.q.size()) != n) throw std::invalid_argument("ServoController: finger " + std::to_string(f) + " joint count differs from its servos");
    out.tau[f].resize(static_cast<Eigen::Index>(n));
    for (size_t j = 0; j < n; ++j) {
      const ServoJointMap& m = maps_[f][j];
      const Eigen::Index jj = static_cast<Eigen::Index>(j);
      const double tau_servo = servos_[f][j]->torque_Nm(servo_units_of(m, s.q[jj]), servo_speed_of(m, s.qd[jj]));
      out.tau[f][jj] = m.sign * tau_servo;
      out.channels.push_back(out.tau[f][jj]);
    }
  }
}

std::vector<std::string> ServoController::channel_names() const {
  std::vector<std::string> names;
  for (size_t f = 0; f < servos_.size(); ++f)
    for (size_t j = 0; j < servos_[f].size(); ++j) names.push_back("servo_tau_f" + std::to_string(f) + "_j" + std::to_string(j) + "_Nm");
  return names;
}

void ServoController::update_servos(const std::vector<Eigen::VectorXd>& q, const std::vector<Eigen::VectorXd>& qd, double dt_s) {
  if (q.size() != servos_.size() || qd.size() != servos_.size()) throw std::invalid_argument("ServoController::update_servos: one q and qd per finger");
  for (size_t f = 0; f < servos_.size(); ++f)
    for (size_t j = 0; j < servos_[f].size(); ++j) {
      const ServoJointMap& m = maps_[f][j];
      const Eigen::Index jj = static_cast<Eigen::Index>(j);
      const double u = servo_units_of(m, q[f][jj]), ud = servo_speed_of(m, qd[f][jj]);
      Ax12Servo& s = *servos_[f][j];
      s.update(u, ud, s.torque_Nm(u, ud), dt_s);
    }
}

}  // namespace softgrasp::plant
