#pragma once
// The simulated plant of the hardware-in-the-loop tests (issue 7; contract in
// /tmp/softgrasp-hil-contract.md, "softgrasp-plant"): the hand's hardware and the world around
// it, stepped in real time by softgrasp-plant.
//
//  - the simulator (sim/simulator.hpp) with hand_preset("three_finger_3j") (= the firmware's
//    hand_config.c geometry), each joint carrying its servo's reflected rotor inertia
//    (Ax12Params::reflected_inertia_kg_m2 as JointModel::armature), and the plan's object
//    (the same readers as `softgrasp sim --hold`) placed at a given pose in the hand frame
//    (= the simulator's world frame); gravity off (loads are applied as wrenches);
//  - nine AX-12A servos on three Dynamixel buses (IDs 1 + 3 f + j, hand_config.c), whose
//    torques drive the joints (ServoController);
//  - three F/T sensors on CAN (base IDs 1 + f, hand_config.c) reading the true fingertip wrench
//    in the sensor frame (= the tip frame, the last link's, hand_config.c R_TS = I), i.e. the
//    force and torque the object exerts ON the fingertip, about the tip centre;
//  - the test rig: a spring-damper fixture holding the object at its start pose until told
//    otherwise, external loads (ramped, held) and pushes, fault switches (sensor silent, servo
//    overload), reference marks; ground truth, peaks and the chain's timing figures.
//
// Model/data split (Pinocchio style): PlantModel is const; PlantData holds the simulator state,
// the devices and the records. Free functions take the plant time t_s [s] (the simulator's
// clock: CLOCK_MONOTONIC minus the start in the real-time loop) and, where the contract's
// timing needs them, the wall (CLOCK_REALTIME) and monotonic times [us] of the event.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/plant/ax12_servo.hpp"
#include "softgrasp/plant/dynamixel_bus_device.hpp"
#include "softgrasp/plant/ft_sensor_device.hpp"
#include "softgrasp/plant/servo_controller.hpp"
#include "softgrasp/plant/timing_stats.hpp"
#include "softgrasp/plant_command_t.hpp"
#include "softgrasp/plant_state_t.hpp"
#include "softgrasp/sim/simulator.hpp"

namespace softgrasp::plant {

inline constexpr int kFingers = 3;
inline constexpr int kJoints = 3;

/// The fixture of the set-up phase: a linear and a torsional spring-damper from the object to
/// its start pose. Stiff against the grasp so that closing the fingers does not move the object
/// (a 5 N grip moves it 0.25 mm at 2e4 N/m; the fingertip's Hertz stiffness 3P / (2 delta) is
/// ~4e3 N/m at 5 N and 2 mm), critically damped for the object's mass and inertia by default.
/// Stable with the integrator's steps: omega = sqrt(2e4 / 0.23 kg) = 295 rad/s.
struct FixtureParams {
  double k_N_per_m = 2e4;
  double k_Nm_per_rad = 50.0;
  double damping_ratio = 1.0;  ///< of each axis, on the object's mass / smallest principal inertia
};

struct PlantOptions {
  Eigen::Vector3d object_p_H_m = Eigen::Vector3d(0, 0, 0.1);             ///< object centre, hand frame
  Eigen::Quaterniond object_q_HO = Eigen::Quaterniond::Identity();         ///< object orientation
  uint64_t seed = 1;                  ///< F/T noise (sensor f gets seed + f)
  FixtureParams fixture;
  Ax12Params servo;                   ///< every servo's physics (AX-12A at 12 V)
  double contact_relaxation_time_s = 2e-3;  ///< Kelvin-Voigt beta of the contacts (as the hold test)
  double rtol = 1e-5;                 ///< the integrator's relative tolerance
  double h_max_s = 1e-3;              ///< its largest step (one firmware tick)
};

struct PlantModel {
  SimModel sim;
  std::string object_name;
  RigidBodyState object_start;                 ///< at rest at the given pose
  std::array<std::array<uint8_t, kJoints>, kFingers> servo_id{};  ///< hand_config.c bus ids
  std::array<std::array<ServoJointMap, kJoints>, kFingers> joint_map{};  ///< hand_config.c servo sign / zero
  std::array<FtSensorParams, kFingers> ft;     ///< base IDs from hand_config.c
  Ax12Params servo;
  double fixture_k_N_per_m = 0, fixture_c_N_s_per_m = 0, fixture_k_Nm_per_rad = 0, fixture_c_Nm_s_per_rad = 0;
  double damage_pressure_Pa = 0;               ///< the object's bruise limit (inf when none)
  double damage_force_N = 0;                   ///< its normal-force limit (inf when none)
  PlantOptions options;
};

/// Builds the plant from a softgrasp-plan/1 document (its `input.object`: shape, mass,
/// material, mu; `input.fingertip`), the servos and sensors of the firmware's hand_config.c.
/// Throws InputError naming the field ("input.object.mass_kg", "--object-quat") when the plan
/// or the options cannot make a plant.
PlantModel make_plant_model(const nlohmann::json& plan_doc, const PlantOptions& options);

/// The test rig's wrench on the object: the fixture spring-damper (while on) plus the external
/// load (a ramp from the previous load to the new one, then held) and a push (a constant
/// wrench over [start, end)). World = hand frame, force at the COM, torque about it.
class RigWrench final : public ObjectWrench {
 public:
  bool fixture_on = true;
  RigidBodyState anchor;             ///< the pose the fixture holds
  double k = 0, c = 0, k_rot = 0, c_rot = 0;
  Vector6d load_from = Vector6d::Zero(), load_to = Vector6d::Zero();
  double load_t0_s = 0, load_ramp_s = 0;
  Vector6d push = Vector6d::Zero();
  double push_t0_s = 0, push_t1_s = 0;

  void compute(double t_s, const RigidBodyState& object, Eigen::Vector3d& F_W_N, Eigen::Vector3d& T_W_Nm) override;
  /// The external load (without the fixture) at t_s: load ramp + push.
  Vector6d external(double t_s) const;
  /// The fixture's wrench alone at this state (zero when off).
  Vector6d fixture_wrench(const RigidBodyState& object) const;
};

struct PlantCounters {
  uint64_t can_rx = 0, can_tx = 0;      ///< frames heard / sent by the plant's sensors
  uint64_t ft_requests = 0;             ///< requests the sensors answered or executed
  uint64_t commands = 0, bad_commands = 0;  ///< plant_command_t handled / refused
  uint64_t setpoints = 0;               ///< hand_setpoints_t seen
  uint64_t steps = 0;                   ///< plant_step_to calls that advanced
  uint64_t integrator_failures = 0;     ///< advance_to returned other than kOk (state kept)
};

struct PlantData {
  SimData sim;
  std::array<std::unique_ptr<DynamixelBusDevice>, kFingers> bus;   ///< finger f's servo bus
  std::array<std::unique_ptr<FtSensorDevice>, kFingers> ft;
  std::shared_ptr<ServoController> servos;
  std::shared_ptr<RigWrench> rig;
  bool wrench_fresh = false;             ///< sensors' wrench set for the present state
  // Records.
  RigidBodyState mark_pose;              ///< reference of displacement / rotation ("mark")
  double max_displacement_since_mark_m = 0, max_rotation_since_mark_rad = 0;
  double max_displacement_m = 0;         ///< over the run, from the start pose
  std::array<double, kFingers> peak_fn_run_N{}, peak_p0_run_Pa{};  ///< over the whole run
  std::array<bool, kFingers> ft_silent{};
  uint64_t sync_writes_seen[kFingers] = {0, 0, 0};
  PlantCounters counters;
  LatencyTracker latency;
  LoopPeriodTracker loop;
  BusLoadMeter bus_load;
  std::vector<std::string> log;          ///< notes of the commands (bounded)
};

/// Devices in their power-on state, the simulator at rest (fingers at the preset's home, the
/// object at its start pose in the fixture), each servo's present = goal position there.
PlantData make_plant_data(const PlantModel& m);

/// Advances the simulator to plant time t_s (no-op when t_s <= its time), then the servos'
/// registers (present position/speed/load, overload timer), the peaks and records.
/// Returns the integrator's status (the state stays at the last accepted step otherwise).
IntegrateStatus plant_step_to(const PlantModel& m, PlantData& d, double t_s);

/// Bytes the firmware wrote on finger `bus`'s line, the last arriving at t_s (the simulator
/// already at t_s: call plant_step_to first). Returns the status packets to put on that line,
/// each with its earliest send time (plant time). Sync writes feed the latency and loop-period
/// figures at (wall_us, mono_us).
std::vector<TimedReply> plant_servo_bytes(const PlantModel& m, PlantData& d, int bus, const uint8_t* bytes, size_t n,
                                          double t_s, int64_t wall_us, int64_t mono_us);

/// One frame heard on CAN at t_s: the bus load, the latency's COMMAND, the sensors' answers
/// (appended to `out`; the caller sends them, and they count in the bus load here).
void plant_can_frame(const PlantModel& m, PlantData& d, const CanFrame& f, int64_t wall_us, int64_t mono_us,
                     std::vector<CanFrame>& out);

/// A hand_setpoints_t with this utime arrived at wall_us (the latency's start).
void plant_setpoints(PlantData& d, int64_t utime_us, int64_t wall_us);

enum class CommandResult { kDone, kQuit, kRefused };
/// A test-rig command (plant_command_t, see its .lcm) at plant time t_s. kRefused (with `why`)
/// for an unknown kind, a bad target or a non-finite number; nothing changes then.
CommandResult plant_command(const PlantModel& m, PlantData& d, const softgrasp::plant_command_t& c, double t_s,
                            std::string* why = nullptr);

/// Ground truth now (evaluates the simulator at its present state).
void fill_plant_state(const PlantModel& m, PlantData& d, softgrasp::plant_state_t& s, int64_t utime_us);

/// The fingertip wrench the sensor of `finger` reads now (force and torque on the tip, about its
/// centre, tip frame): Fx Fy Fz [N] Tx Ty Tz [N m].
Vector6d true_tip_wrench_S(const PlantModel& m, PlantData& d, int finger);

/// Fingertip centre of `finger` now, hand frame [m].
Eigen::Vector3d tip_position_H(const PlantModel& m, PlantData& d, int finger);

/// The report (`--report`): timing figures, counters, peaks, penetration, displacement, final
/// state. Extra fields (e.g. the real-time loop's own costs) are merged in by the caller.
nlohmann::json plant_report_json(const PlantModel& m, PlantData& d, int64_t mono_now_us);

}  // namespace softgrasp::plant
