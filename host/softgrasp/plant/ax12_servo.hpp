#pragma once
// One Dynamixel AX-12A as the DEVICE sees it: the 50-byte control table with the factory
// defaults, the register semantics of ROBOTIS Dynamixel Protocol 1.0
// (AX-12A e-manual, control table), and the servo's position loop as a torque for
// the plant's joint. An implementation independent of the firmware's driver (it shares only the
// constants of softgrasp_fw/dynamixel.h and softgrasp_fw/servo_map.h).
//
// Directions: "CCW" = increasing position units = positive servo torque / speed. The plant maps
// servo units to its joint angle with servo_map.h's sign and zero (q = sign (u - zero) * rad/unit).
//
// Position loop (the model behind torque_Nm()):
//   e = goal - present [units]; the CW margin/slope (addr 26/28) apply for e < 0, CCW (27/29)
//   for e > 0 (the direction the servo must turn).
//   |e| <= margin                 -> 0                     (the compliance margin: dead zone)
//   |e| >  margin                 -> tau_stall (punch/1023 + (|e| - margin) / slope)
//                                    (punch: the minimum drive just past the margin; the slope:
//                                    error over which the drive rises by the full stall torque,
//                                    so the stiffness is tau_stall / (slope * rad/unit), with the
//                                    default 32 units = 0.164 rad -> 9.2 N m/rad, the k_s the
//                                    firmware's hand_config.c assumes)
//   then saturated at cap = min(torque limit (34), max torque (14)) / 1023 * tau_stall,
//   and by the DC motor's torque-speed line in the drive direction:
//     |tau| <= tau_stall (1 - w_dir / w_limit), w_dir = speed * sign(tau), clamped at >= 0
//     (w_limit = the no-load speed, or the moving speed (32) when that is set and slower);
//   zero when torque enable (24) is 0 or the torque limit is 0 (alarm shutdown).
// Goal positions outside the CW/CCW angle limits (6/8) are clamped to them for the motion and
// answered with the angle-limit error bit (1), as the e-manual describes.
//
// Overload (error bit 5): set when the output stays saturated at the servo's own ceiling, the
// max torque (addr 14; with the factory 1023 that is the stall torque), for kOverloadTime_s;
// or while the plant forces it (force_overload). The torque LIMIT (34) is not the trigger: the
// firmware commands every joint torque as a torque limit with an overdriven goal (servo_map.h),
// so saturation at the limit is its normal operating point. With the overload bit set in alarm
// shutdown (18, factory 36 = overheat | overload), the servo turns its torque off by setting the
// torque limit to 0 (e-manual, addr 34: "if Alarm Shutdown is triggered, the motor loses its
// torque because the value becomes 0; writing a value other than 0 lets the motor be used
// again"). Writing a non-zero torque limit clears a detected (not a forced) overload and re-arms
// the timer. Overheat (bit 2) and input voltage (bit 0) come from the temperature/voltage the
// plant sets against the limits at 11/12/13.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

extern "C" {
#include "softgrasp_fw/dynamixel.h"
#include "softgrasp_fw/servo_map.h"
}

namespace softgrasp::plant {

// Control-table addresses the firmware's dynamixel.h does not name (AX-12A e-manual).
inline constexpr uint8_t kAxAddrModelNumber = 0;       // u16, 12 for the AX-12A, read-only
inline constexpr uint8_t kAxAddrFirmwareVersion = 2;   // read-only
inline constexpr uint8_t kAxAddrCwAngleLimit = 6;      // u16
inline constexpr uint8_t kAxAddrCcwAngleLimit = 8;     // u16
inline constexpr uint8_t kAxAddrTemperatureLimit = 11; // [deg C]
inline constexpr uint8_t kAxAddrMinVoltage = 12;       // [0.1 V]
inline constexpr uint8_t kAxAddrMaxVoltage = 13;       // [0.1 V]
inline constexpr uint8_t kAxAddrMaxTorque = 14;        // u16, 0..1023
inline constexpr uint8_t kAxAddrStatusReturnLevel = 16;
inline constexpr uint8_t kAxAddrAlarmLed = 17;
inline constexpr uint8_t kAxAddrAlarmShutdown = 18;
inline constexpr uint8_t kAxAddrLed = 25;
inline constexpr uint8_t kAxAddrCwComplianceMargin = 26;
inline constexpr uint8_t kAxAddrCcwComplianceMargin = 27;
inline constexpr uint8_t kAxAddrCwComplianceSlope = 28;
inline constexpr uint8_t kAxAddrCcwComplianceSlope = 29;
inline constexpr uint8_t kAxAddrPresentSpeed = 38;     // u16, bit 10 = CW
inline constexpr uint8_t kAxAddrPresentVoltage = 42;   // [0.1 V]
inline constexpr uint8_t kAxAddrPresentTemperature = 43; // [deg C]
inline constexpr uint8_t kAxAddrRegistered = 44;
inline constexpr uint8_t kAxAddrMoving = 46;
inline constexpr uint8_t kAxAddrLock = 47;
inline constexpr uint8_t kAxAddrPunch = 48;            // u16, 32..1023
inline constexpr size_t kAxTableSize = 50;             // addresses 0..49

inline constexpr uint16_t kAxModelNumber = 12;         // AX-12A model number
inline constexpr double kAxStallTorque12V_Nm = 1.5;    // e-manual: 1.5 N m at 12 V, 1.5 A
inline constexpr double kAxNoLoadSpeed12V_rpm = 59.0;  // e-manual: 59 rev/min at 12 V
inline constexpr double kAxGearRatio = 254.0;          // e-manual: 254 : 1
inline constexpr double kAxSpeedRpmPerUnit = 0.111;    // e-manual: moving/present speed unit
inline constexpr double kAxReturnDelayUsPerUnit = 2.0; // e-manual: 2 us per unit (addr 5)

/// Physical parameters of one servo (defaults: AX-12A at 12 V).
struct Ax12Params {
  double stall_torque_Nm = kAxStallTorque12V_Nm;
  double no_load_speed_rad_s = kAxNoLoadSpeed12V_rpm * 2.0 * 3.14159265358979323846 / 60.0;  // 6.18
  /// Rotor + gear-train inertia reflected to the output shaft (N^2 J_rotor), for the plant to
  /// add to the joint's inertia. ROBOTIS publishes no rotor inertia for the AX-12A; the number
  /// is N^2 J_m with N = 254 and J_m ~ 1.0e-8 kg m^2 (a cored 6 W class micro motor of
  /// ~12 mm rotor; the datasheets of that size give 0.5-1.5 g cm^2 = 0.5-1.5e-8 kg m^2,
  /// e.g. Maxon/Mabuchi 12-16 mm cored motors), i.e. 254^2 * 1.0e-8 = 6.5e-4 kg m^2; it lies
  /// within the 2e-4..2e-3 kg m^2 "armature" values hobby-servo models use (MuJoCo/Gazebo).
  double reflected_inertia_kg_m2 = kAxGearRatio * kAxGearRatio * 1.0e-8;
  /// Time the output must stay saturated at the max torque before the overload bit is set.
  /// ROBOTIS does not publish it; 1.0 s: the e-manual's overload is a sustained condition
  /// ("the current load cannot be controlled by the set torque"), not a transient.
  double overload_time_s = 1.0;
  double supply_voltage_V = 12.0;  ///< reported at addr 42 (x10)
  double temperature_C = 32.0;     ///< reported at addr 43
};

/// Bits of the instruction's status reply a table access produced (0 = ok).
using DxlError = uint8_t;

class Ax12Servo {
 public:
  /// A servo with the factory control table, then `id` written to addr 3 (the factory ID is 1).
  explicit Ax12Servo(uint8_t id = 1, const Ax12Params& params = {});

  uint8_t id() const { return table_[SG_AX_ADDR_ID]; }
  const Ax12Params& params() const { return params_; }

  // ---- control table (the bus device calls these for the instruction packets) ----------
  /// READ: copies len bytes from addr into out (which must hold len). Errors: len == 0 or
  /// addr + len > 50 -> range bit (nothing copied).
  DxlError read(uint8_t addr, uint8_t len, uint8_t* out) const;
  /// WRITE of n bytes from addr, all-or-nothing: an address past 49, a read-only or reserved
  /// byte (0-2 model/firmware, 10, 19, 20-23, 36-46 but 47 lock) or a register whose value
  /// would leave its e-manual range (e.g. status return level 3, punch < 32, slope 255)
  /// -> range bit (3), nothing written; EEPROM (0-23) while Lock (47) is 1 -> range bit too.
  /// Goal outside the angle limits: written, error bit 1 in the reply (the motion is clamped).
  DxlError write(uint8_t addr, const uint8_t* data, size_t n);
  /// REG WRITE: checks as write() and stores the write (one pending at a time, a new one
  /// replaces it); Registered (44) = 1.
  DxlError reg_write(uint8_t addr, const uint8_t* data, size_t n);
  /// ACTION: applies the registered write; none registered -> instruction bit (6).
  DxlError action();
  /// FACTORY RESET: the factory table (ID 1 again, as the real servo; baud 1).
  void factory_reset();

  uint8_t byte(uint8_t addr) const { return table_.at(addr); }
  uint16_t word(uint8_t addr) const { return (uint16_t)(table_.at(addr) | (table_.at(addr + 1) << 8)); }
  const std::array<uint8_t, kAxTableSize>& table() const { return table_; }

  /// Error byte of the next status packet's persistent part: input voltage (0), overheat (2),
  /// overload (5). The per-packet bits (angle 1, range 3, checksum 4, instruction 6) are
  /// added by the caller from the access's DxlError.
  uint8_t status_error() const { return error_bits_; }
  uint8_t status_return_level() const { return table_[kAxAddrStatusReturnLevel]; }
  /// Return delay [s] = addr 5 x 2 us.
  double return_delay_s() const;

  // ---- physics (the plant's joint) --------------------------------------------------------
  /// Output torque [N m] about the servo's CCW axis at the present position [units, fractional]
  /// and speed [units/s, CCW positive]: the loop described at the top of this file.
  double torque_Nm(double present_units, double speed_units_s) const;
  /// After the plant has integrated dt_s with `torque_Nm`: stores present position (36,
  /// rounded, clamped 0..1023), speed (38: |speed| in 0.111 rpm units, bit 10 = CW) and load
  /// (40: |torque| / stall * 1023, bit 10 = CW i.e. torque < 0); until a goal position is
  /// written (since power-on or factory reset) the goal (30) follows the present position, so
  /// torque enable holds the joint where it is; the moving flag (46: |speed|
  /// >= 1 unit of 0.111 rpm), voltage (42) and temperature (43), updates the overload timer and
  /// the error bits and performs the alarm shutdown.
  void update(double present_units, double speed_units_s, double torque_Nm, double dt_s);
  /// The plant's fault command: while forced, the overload bit is set (and, with bit 5 in the
  /// alarm shutdown mask, torque stays off: limit 0 at every update). Releasing it leaves the
  /// servo in shutdown until a non-zero torque limit is written.
  void force_overload(bool on);
  bool overload_forced() const { return forced_overload_; }
  /// The alarm shutdown is in effect (torque limit set to 0 by the servo).
  bool shut_down() const { return shutdown_; }
  void set_supply_voltage(double v) { params_.supply_voltage_V = v; }
  void set_temperature(double c) { params_.temperature_C = c; }

  /// Helpers of the unit conventions (servo_map.h: 300 deg over 1023 units).
  static double units_per_s_from_rad_s(double w) { return w / SG_AX_RAD_PER_UNIT; }
  static double rad_s_from_units_per_s(double u) { return u * SG_AX_RAD_PER_UNIT; }

 private:
  struct Pending {
    uint8_t addr = 0;
    std::vector<uint8_t> data;
  };
  DxlError check_write(uint8_t addr, const uint8_t* data, size_t n, std::array<uint8_t, kAxTableSize>& out) const;
  void apply_write(uint8_t addr, size_t n, const std::array<uint8_t, kAxTableSize>& staged);
  void set_word(uint8_t addr, uint16_t v);
  void shutdown_if_alarm();

  Ax12Params params_;
  std::array<uint8_t, kAxTableSize> table_{};
  std::optional<Pending> pending_;
  uint8_t error_bits_ = 0;
  double saturated_s_ = 0;
  bool forced_overload_ = false;
  bool goal_written_ = false;  ///< a goal was written since power-on / factory reset
  bool shutdown_ = false;
};

/// The factory control table of the AX-12A (e-manual defaults; ID 1).
std::array<uint8_t, kAxTableSize> ax12_factory_table();

}  // namespace softgrasp::plant
