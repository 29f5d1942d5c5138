// AX-12A device model: control table (ROBOTIS AX-12A e-manual, "Control Table") and position
// loop; the conventions are documented in ax12_servo.hpp.
#include "softgrasp/plant/ax12_servo.hpp"

#include <algorithm>
#include <cmath>

namespace softgrasp::plant {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadSPerSpeedUnit = kAxSpeedRpmPerUnit * 2.0 * kPi / 60.0;  // 0.111 rpm

// Factory values (e-manual, initial values of the EEPROM and RAM areas).
constexpr uint8_t kFactoryFirmwareVersion = 24;  // reported by AX-12A units of the current batch
constexpr uint8_t kFactoryId = 1;
constexpr uint8_t kFactoryBaud = 1;              // 2 Mbps / (1 + 1) = 1 Mbps
constexpr uint8_t kFactoryReturnDelay = 250;     // x 2 us = 0.5 ms
constexpr uint16_t kFactoryCcwLimit = SG_AX_UNITS_MAX;
constexpr uint8_t kFactoryTemperatureLimit = 70; // [deg C]
constexpr uint8_t kFactoryMinVoltage = 60;       // 6.0 V
constexpr uint8_t kFactoryMaxVoltage = 140;      // 14.0 V
constexpr uint16_t kFactoryMaxTorque = SG_AX_UNITS_MAX;
constexpr uint8_t kFactoryStatusReturn = 2;
constexpr uint8_t kFactoryAlarm = SG_DXL_ERR_OVERHEAT | SG_DXL_ERR_OVERLOAD;  // 36
constexpr uint8_t kFactoryMargin = 1;
constexpr uint8_t kFactorySlope = 32;
constexpr uint16_t kFactoryPunch = 32;
constexpr uint16_t kCentreUnits = 512;           // the e-manual's "Goal Position" picture: 150 deg

enum Access : uint8_t { kReserved, kRO, kRW };

// One register of the control table: its first address, size, access and value range.
struct Reg {
  uint8_t addr, size;
  Access access;
  uint16_t min, max;
  bool eeprom;
};

// e-manual ranges (the AX-12(A) manual's "Range" column); moving speed's upper bound is 2047 in
// wheel mode (both angle limits 0), checked in check_write.
constexpr Reg kRegs[] = {
    {kAxAddrModelNumber, 2, kRO, 0, 0xFFFF, true},
    {kAxAddrFirmwareVersion, 1, kRO, 0, 255, true},
    {SG_AX_ADDR_ID, 1, kRW, 0, 253, true},
    {SG_AX_ADDR_BAUD, 1, kRW, 0, 254, true},
    {SG_AX_ADDR_RETURN_DELAY, 1, kRW, 0, 254, true},
    {kAxAddrCwAngleLimit, 2, kRW, 0, SG_AX_UNITS_MAX, true},
    {kAxAddrCcwAngleLimit, 2, kRW, 0, SG_AX_UNITS_MAX, true},
    {10, 1, kReserved, 0, 0, true},
    {kAxAddrTemperatureLimit, 1, kRW, 0, 150, true},
    {kAxAddrMinVoltage, 1, kRW, 50, 250, true},
    {kAxAddrMaxVoltage, 1, kRW, 50, 250, true},
    {kAxAddrMaxTorque, 2, kRW, 0, SG_AX_UNITS_MAX, true},
    {kAxAddrStatusReturnLevel, 1, kRW, 0, 2, true},
    {kAxAddrAlarmLed, 1, kRW, 0, 127, true},
    {kAxAddrAlarmShutdown, 1, kRW, 0, 127, true},
    {19, 1, kReserved, 0, 0, true},
    {20, 2, kRO, 0, 0xFFFF, true},  // down calibration (older manuals; read-only)
    {22, 2, kRO, 0, 0xFFFF, true},  // up calibration
    {SG_AX_ADDR_TORQUE_ENABLE, 1, kRW, 0, 1, false},
    {kAxAddrLed, 1, kRW, 0, 1, false},
    {kAxAddrCwComplianceMargin, 1, kRW, 0, 255, false},
    {kAxAddrCcwComplianceMargin, 1, kRW, 0, 255, false},
    {kAxAddrCwComplianceSlope, 1, kRW, 0, 254, false},
    {kAxAddrCcwComplianceSlope, 1, kRW, 0, 254, false},
    {SG_AX_ADDR_GOAL_POSITION, 2, kRW, 0, SG_AX_UNITS_MAX, false},
    {SG_AX_ADDR_MOVING_SPEED, 2, kRW, 0, 2047, false},
    {SG_AX_ADDR_TORQUE_LIMIT, 2, kRW, 0, SG_AX_UNITS_MAX, false},
    {SG_AX_ADDR_PRESENT_POSITION, 2, kRO, 0, 0xFFFF, false},
    {kAxAddrPresentSpeed, 2, kRO, 0, 0xFFFF, false},
    {SG_AX_ADDR_PRESENT_LOAD, 2, kRO, 0, 0xFFFF, false},
    {kAxAddrPresentVoltage, 1, kRO, 0, 255, false},
    {kAxAddrPresentTemperature, 1, kRO, 0, 255, false},
    {kAxAddrRegistered, 1, kRO, 0, 1, false},
    {45, 1, kReserved, 0, 0, false},
    {kAxAddrMoving, 1, kRO, 0, 1, false},
    {kAxAddrLock, 1, kRW, 0, 1, false},
    {kAxAddrPunch, 2, kRW, 32, SG_AX_UNITS_MAX, false},
};

const Reg& reg_of(uint8_t addr) {
  for (const Reg& r : kRegs)
    if (addr >= r.addr && addr < r.addr + r.size) return r;
  return kRegs[0];  // unreachable for addr < 50: the table covers 0..49
}

uint16_t word_of(const std::array<uint8_t, kAxTableSize>& t, uint8_t a) {
  return (uint16_t)(t[a] | (t[a + 1] << 8));
}

// e-manual, Compliance Slope: 7 steps, the representative value is the one used internally.
double slope_units(uint8_t v) {
  if (v < 4) return 2;
  if (v < 8) return 4;
  if (v < 16) return 8;
  if (v < 32) return 16;
  if (v < 64) return 32;
  if (v < 128) return 64;
  return 128;
}

}  // namespace

std::array<uint8_t, kAxTableSize> ax12_factory_table() {
  std::array<uint8_t, kAxTableSize> t{};
  auto put16 = [&](uint8_t a, uint16_t v) { t[a] = (uint8_t)(v & 0xFF); t[a + 1] = (uint8_t)(v >> 8); };
  put16(kAxAddrModelNumber, kAxModelNumber);
  t[kAxAddrFirmwareVersion] = kFactoryFirmwareVersion;
  t[SG_AX_ADDR_ID] = kFactoryId;
  t[SG_AX_ADDR_BAUD] = kFactoryBaud;
  t[SG_AX_ADDR_RETURN_DELAY] = kFactoryReturnDelay;
  put16(kAxAddrCwAngleLimit, 0);
  put16(kAxAddrCcwAngleLimit, kFactoryCcwLimit);
  t[kAxAddrTemperatureLimit] = kFactoryTemperatureLimit;
  t[kAxAddrMinVoltage] = kFactoryMinVoltage;
  t[kAxAddrMaxVoltage] = kFactoryMaxVoltage;
  put16(kAxAddrMaxTorque, kFactoryMaxTorque);
  t[kAxAddrStatusReturnLevel] = kFactoryStatusReturn;
  t[kAxAddrAlarmLed] = kFactoryAlarm;
  t[kAxAddrAlarmShutdown] = kFactoryAlarm;
  t[SG_AX_ADDR_TORQUE_ENABLE] = 0;
  t[kAxAddrLed] = 0;
  t[kAxAddrCwComplianceMargin] = kFactoryMargin;
  t[kAxAddrCcwComplianceMargin] = kFactoryMargin;
  t[kAxAddrCwComplianceSlope] = kFactorySlope;
  t[kAxAddrCcwComplianceSlope] = kFactorySlope;
  // At power-on the goal is the present position (the servo holds still once enabled); the
  // plant's update() keeps it there until a goal is written. Before the first update: the
  // centre of the range.
  put16(SG_AX_ADDR_GOAL_POSITION, kCentreUnits);
  put16(SG_AX_ADDR_PRESENT_POSITION, kCentreUnits);
  put16(SG_AX_ADDR_MOVING_SPEED, 0);
  put16(SG_AX_ADDR_TORQUE_LIMIT, kFactoryMaxTorque);  // = Max Torque at power-on
  t[kAxAddrRegistered] = 0;
  t[kAxAddrMoving] = 0;
  t[kAxAddrLock] = 0;
  put16(kAxAddrPunch, kFactoryPunch);
  return t;
}

Ax12Servo::Ax12Servo(uint8_t id, const Ax12Params& params) : params_(params), table_(ax12_factory_table()) {
  table_[SG_AX_ADDR_ID] = id;
  table_[kAxAddrPresentVoltage] = (uint8_t)std::clamp(std::lround(params_.supply_voltage_V * 10.0), 0L, 255L);
  table_[kAxAddrPresentTemperature] = (uint8_t)std::clamp(std::lround(params_.temperature_C), 0L, 255L);
}

void Ax12Servo::set_word(uint8_t addr, uint16_t v) {
  table_[addr] = (uint8_t)(v & 0xFF);
  table_[addr + 1] = (uint8_t)(v >> 8);
}

double Ax12Servo::return_delay_s() const {
  return kAxReturnDelayUsPerUnit * 1e-6 * table_[SG_AX_ADDR_RETURN_DELAY];
}

DxlError Ax12Servo::read(uint8_t addr, uint8_t len, uint8_t* out) const {
  if (len == 0 || (size_t)addr + len > kAxTableSize) return SG_DXL_ERR_RANGE;
  std::copy(table_.begin() + addr, table_.begin() + addr + len, out);
  return 0;
}

DxlError Ax12Servo::check_write(uint8_t addr, const uint8_t* data, size_t n,
                                std::array<uint8_t, kAxTableSize>& staged) const {
  if (n == 0 || (size_t)addr + n > kAxTableSize) return SG_DXL_ERR_RANGE;
  staged = table_;
  std::copy(data, data + n, staged.begin() + addr);
  const bool locked = table_[kAxAddrLock] != 0;
  for (size_t a = addr; a < addr + n; ++a) {
    const Reg& r = reg_of((uint8_t)a);
    if (r.access != kRW) return SG_DXL_ERR_RANGE;  // read-only / reserved: "beyond the range of usage"
    if (r.eeprom && locked) return SG_DXL_ERR_RANGE;
  }
  // Every register touched (even one byte of a word) must hold a valid value afterwards.
  const bool wheel = word_of(staged, kAxAddrCwAngleLimit) == 0 && word_of(staged, kAxAddrCcwAngleLimit) == 0;
  for (size_t a = addr; a < addr + n;) {
    const Reg& r = reg_of((uint8_t)a);
    const uint16_t v = r.size == 2 ? word_of(staged, r.addr) : staged[r.addr];
    uint16_t hi = r.max;
    if (r.addr == SG_AX_ADDR_MOVING_SPEED && !wheel) hi = SG_AX_UNITS_MAX;
    if (v < r.min || v > hi) return SG_DXL_ERR_RANGE;
    if (r.addr == kAxAddrLock && locked && v == 0) return SG_DXL_ERR_RANGE;  // only a power cycle unlocks
    a = (size_t)r.addr + r.size;
  }
  return 0;
}

void Ax12Servo::apply_write(uint8_t addr, size_t n, const std::array<uint8_t, kAxTableSize>& staged) {
  table_ = staged;
  if (addr <= SG_AX_ADDR_GOAL_POSITION + 1 && addr + n > SG_AX_ADDR_GOAL_POSITION) goal_written_ = true;
  const bool limit_written = addr <= SG_AX_ADDR_TORQUE_LIMIT + 1 && addr + n > SG_AX_ADDR_TORQUE_LIMIT;
  if (limit_written && word(SG_AX_ADDR_TORQUE_LIMIT) != 0) {
    // e-manual, Torque Limit: after an alarm shutdown, a non-zero value lets the motor run again.
    shutdown_ = false;
    if (!forced_overload_) error_bits_ &= (uint8_t)~SG_DXL_ERR_OVERLOAD;
    saturated_s_ = 0;
    shutdown_if_alarm();  // a condition still present (forced overload, overheat) trips it again
  }
}

DxlError Ax12Servo::write(uint8_t addr, const uint8_t* data, size_t n) {
  std::array<uint8_t, kAxTableSize> staged;
  const DxlError e = check_write(addr, data, n, staged);
  if (e) return e;
  apply_write(addr, n, staged);
  DxlError out = 0;
  const bool goal_written = addr <= SG_AX_ADDR_GOAL_POSITION + 1 && addr + n > SG_AX_ADDR_GOAL_POSITION;
  if (goal_written) {
    const uint16_t g = word(SG_AX_ADDR_GOAL_POSITION), cw = word(kAxAddrCwAngleLimit), ccw = word(kAxAddrCcwAngleLimit);
    const bool wheel = cw == 0 && ccw == 0;
    if (!wheel && (g < cw || g > ccw)) out |= SG_DXL_ERR_ANGLE;  // e-manual, Angle Limit Error
  }
  return out;
}

DxlError Ax12Servo::reg_write(uint8_t addr, const uint8_t* data, size_t n) {
  std::array<uint8_t, kAxTableSize> staged;
  const DxlError e = check_write(addr, data, n, staged);
  if (e) return e;
  pending_ = Pending{addr, std::vector<uint8_t>(data, data + n)};
  table_[kAxAddrRegistered] = 1;
  return 0;
}

DxlError Ax12Servo::action() {
  if (!pending_) return SG_DXL_ERR_INSTRUCTION;  // e-manual: Action without reg_write
  const Pending p = *pending_;
  pending_.reset();
  table_[kAxAddrRegistered] = 0;
  return write(p.addr, p.data.data(), p.data.size());
}

void Ax12Servo::factory_reset() {
  const uint8_t v = table_[kAxAddrPresentVoltage], t = table_[kAxAddrPresentTemperature];
  const uint16_t pos = word(SG_AX_ADDR_PRESENT_POSITION);
  table_ = ax12_factory_table();
  table_[kAxAddrPresentVoltage] = v;
  table_[kAxAddrPresentTemperature] = t;
  set_word(SG_AX_ADDR_PRESENT_POSITION, pos);
  set_word(SG_AX_ADDR_GOAL_POSITION, pos);
  pending_.reset();
  goal_written_ = false;
  shutdown_ = false;
  saturated_s_ = 0;
  error_bits_ = forced_overload_ ? SG_DXL_ERR_OVERLOAD : 0;
}

double Ax12Servo::torque_Nm(double present_units, double speed_units_s) const {
  if (table_[SG_AX_ADDR_TORQUE_ENABLE] == 0 || shutdown_) return 0.0;
  const uint16_t cap_units = std::min(word(SG_AX_ADDR_TORQUE_LIMIT), word(kAxAddrMaxTorque));
  if (cap_units == 0) return 0.0;
  const uint16_t cw = word(kAxAddrCwAngleLimit), ccw = word(kAxAddrCcwAngleLimit);
  if (cw == 0 && ccw == 0) return 0.0;  // wheel mode is not modelled: the hand's joints never use it
  const double goal = std::clamp<double>(word(SG_AX_ADDR_GOAL_POSITION), std::min(cw, ccw), std::max(cw, ccw));
  const double e = goal - present_units;
  const bool ccw_drive = e > 0;
  const double margin = table_[ccw_drive ? kAxAddrCcwComplianceMargin : kAxAddrCwComplianceMargin];
  const double slope = slope_units(table_[ccw_drive ? kAxAddrCcwComplianceSlope : kAxAddrCwComplianceSlope]);
  const double ae = std::fabs(e);
  if (ae <= margin) return 0.0;
  const double stall = params_.stall_torque_Nm;
  const double full = (double)SG_AX_UNITS_MAX;
  double frac = word(kAxAddrPunch) / full + (ae - margin) / slope;
  frac = std::min(frac, cap_units / full);
  // The DC motor's torque-speed line, in the drive direction.
  double w_limit = params_.no_load_speed_rad_s;
  const uint16_t ms = word(SG_AX_ADDR_MOVING_SPEED) & 0x3FF;
  if (ms > 0) w_limit = std::min(w_limit, ms * kRadSPerSpeedUnit);
  const double w_dir = rad_s_from_units_per_s(speed_units_s) * (ccw_drive ? 1.0 : -1.0);
  const double avail = std::max(0.0, stall * (1.0 - w_dir / w_limit));
  const double mag = std::min(frac * stall, avail);
  return ccw_drive ? mag : -mag;
}

void Ax12Servo::shutdown_if_alarm() {
  if (error_bits_ & table_[kAxAddrAlarmShutdown]) {
    set_word(SG_AX_ADDR_TORQUE_LIMIT, 0);  // e-manual, Alarm Shutdown: Torque Limit = 0
    shutdown_ = true;
  }
}

void Ax12Servo::update(double present_units, double speed_units_s, double torque, double dt_s) {
  const double full = (double)SG_AX_UNITS_MAX;
  const uint16_t pos = (uint16_t)std::clamp(std::lround(present_units), 0L, (long)SG_AX_UNITS_MAX);
  set_word(SG_AX_ADDR_PRESENT_POSITION, pos);
  // Until the master writes a goal, the goal is where the horn is: enabling torque holds the
  // joint still instead of swinging it to an arbitrary power-on value.
  if (!goal_written_) set_word(SG_AX_ADDR_GOAL_POSITION, pos);
  const double w = rad_s_from_units_per_s(speed_units_s);
  const long sp = std::min(std::lround(std::fabs(w) / kRadSPerSpeedUnit), (long)SG_AX_UNITS_MAX);
  set_word(kAxAddrPresentSpeed, (uint16_t)(sp | (w < 0 && sp > 0 ? SG_AX_LOAD_DIR_BIT : 0u)));
  const long ld = std::min(std::lround(std::fabs(torque) / params_.stall_torque_Nm * full), (long)SG_AX_UNITS_MAX);
  set_word(SG_AX_ADDR_PRESENT_LOAD, (uint16_t)(ld | (torque < 0 && ld > 0 ? SG_AX_LOAD_DIR_BIT : 0u)));
  table_[kAxAddrMoving] = sp >= 1 ? 1 : 0;
  const long v10 = std::clamp(std::lround(params_.supply_voltage_V * 10.0), 0L, 255L);
  const long tc = std::clamp(std::lround(params_.temperature_C), 0L, 255L);
  table_[kAxAddrPresentVoltage] = (uint8_t)v10;
  table_[kAxAddrPresentTemperature] = (uint8_t)tc;

  uint8_t bits = error_bits_ & SG_DXL_ERR_OVERLOAD;
  if (v10 < table_[kAxAddrMinVoltage] || v10 > table_[kAxAddrMaxVoltage]) bits |= SG_DXL_ERR_VOLTAGE;
  if (tc > table_[kAxAddrTemperatureLimit]) bits |= SG_DXL_ERR_OVERHEAT;
  // Overload: the output at the servo's ceiling (max torque) for overload_time_s.
  const double ceiling = word(kAxAddrMaxTorque) / full * params_.stall_torque_Nm;
  const bool at_ceiling = ceiling > 0 && std::fabs(torque) >= ceiling * (1.0 - 1e-9);
  if (at_ceiling) {
    saturated_s_ += dt_s;
    // (1 ns of slack: ten steps of 0.1 s sum to 0.99999999999999989 s)
    if (saturated_s_ >= params_.overload_time_s - 1e-9) bits |= SG_DXL_ERR_OVERLOAD;
  } else {
    saturated_s_ = 0;
    if (!shutdown_) bits &= (uint8_t)~SG_DXL_ERR_OVERLOAD;  // a detected overload that ended
  }
  if (forced_overload_) bits |= SG_DXL_ERR_OVERLOAD;
  error_bits_ = bits;
  shutdown_if_alarm();
}

void Ax12Servo::force_overload(bool on) {
  forced_overload_ = on;
  if (on) {
    error_bits_ |= SG_DXL_ERR_OVERLOAD;
    shutdown_if_alarm();
  }
}

}  // namespace softgrasp::plant
