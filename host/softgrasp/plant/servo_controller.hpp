#pragma once
// The simulator's controller seam (sim/controller.hpp) filled by the hand's real actuators: the
// joint torques of the three-finger hand come from its nine AX-12A models (ax12_servo.hpp),
// whose registers the firmware writes over the Dynamixel buses. The simulator evaluates this
// at every stage of its integrator, so each servo's position loop (compliance, torque limit,
// torque-speed line) is integrated with the hand's dynamics, not sampled.
//
// Joint angle <-> servo units exactly as the firmware maps them (servo_map.h, values of
// hand_config.c): q = sign (u - zero) SG_AX_RAD_PER_UNIT, so u = zero + sign q / SG_AX_RAD_PER_UNIT,
// du/dt = sign qd / SG_AX_RAD_PER_UNIT, and the servo's CCW torque acts on the joint as
// tau_joint = sign tau_servo (the servo's positive rotation is the joint's axis when sign = +1).
// The servo's reflected rotor inertia is in the hand model (JointModel::armature, added by the
// plant), the friction in JointModel::damping.
#include <vector>

#include "softgrasp/plant/ax12_servo.hpp"
#include "softgrasp/sim/controller.hpp"

namespace softgrasp::plant {

/// One joint's servo mapping (servo_map.h's sg_servo_joint_cfg_t sign and zero).
struct ServoJointMap {
  int sign = 1;
  double zero_units = 512;
};

/// u = zero + sign q / SG_AX_RAD_PER_UNIT [units, fractional].
double servo_units_of(const ServoJointMap& m, double q_rad);
/// du/dt = sign qd / SG_AX_RAD_PER_UNIT [units/s].
double servo_speed_of(const ServoJointMap& m, double qd_rad_s);
/// q = sign (u - zero) SG_AX_RAD_PER_UNIT [rad] (the firmware's sg_servo_units_to_rad in double).
double joint_angle_of(const ServoJointMap& m, double units);

class ServoController final : public Controller {
 public:
  /// servos[f][j] drives joint j of finger f (not owned: they must outlive the controller);
  /// maps[f][j] its mapping. Throws std::invalid_argument on a null servo or ragged sizes.
  ServoController(std::vector<std::vector<Ax12Servo*>> servos, std::vector<std::vector<ServoJointMap>> maps);
  /// tau[f][j] = sign torque_Nm(u(q), du/dt(qd)); channels: the joint torques [N m].
  void compute(const ControlInput& in, ControlOutput& out) override;
  std::vector<std::string> channel_names() const override;

  /// The servos' state after the plant integrated dt_s up to (q, qd): each servo's update()
  /// with its torque there (present position/speed/load, overload timer, alarm shutdown).
  void update_servos(const std::vector<Eigen::VectorXd>& q, const std::vector<Eigen::VectorXd>& qd, double dt_s);

  const std::vector<std::vector<Ax12Servo*>>& servos() const { return servos_; }
  const std::vector<std::vector<ServoJointMap>>& maps() const { return maps_; }

 private:
  std::vector<std::vector<Ax12Servo*>> servos_;
  std::vector<std::vector<ServoJointMap>> maps_;
};

}  // namespace softgrasp::plant
