// Tests for plant/ax12_servo: the factory control table against the AX-12A e-manual's initial
// values, read-only / out-of-range / locked writes (range bit), angle-limit and instruction
// errors, reg write + action, factory reset; the position loop's torque at points computed by
// hand (margin, punch + slope, slope steps, saturation at the torque limit and at max torque,
// the torque-speed line, moving speed, torque off); the present position/speed/load encoding
// (cross-checked with the firmware's own servo_map decoding); overload after the documented
// time at the ceiling, alarm shutdown and its recovery, the forced overload, overheat/voltage.
#include "sg_test.hpp"

#include "softgrasp/plant/ax12_servo.hpp"

using namespace softgrasp::plant;

namespace {

constexpr double kStall = 1.5;          // e-manual, N m at 12 V
constexpr double kPunchFrac = 32.0 / 1023.0;

void write8(Ax12Servo& s, uint8_t addr, uint8_t v, DxlError expect = 0) {
  assert_int_equal(s.write(addr, &v, 1), expect);
}
void write16(Ax12Servo& s, uint8_t addr, uint16_t v, DxlError expect = 0) {
  const uint8_t b[2] = {(uint8_t)(v & 0xFF), (uint8_t)(v >> 8)};
  assert_int_equal(s.write(addr, b, 2), expect);
}

Ax12Servo enabled_servo(uint16_t goal = 512) {
  Ax12Servo s(4);
  write8(s, SG_AX_ADDR_TORQUE_ENABLE, 1);
  write16(s, SG_AX_ADDR_GOAL_POSITION, goal);
  return s;
}

}  // namespace

static void factory_table_matches_the_emanual(void** /*state*/) {
  const Ax12Servo s(7);
  uint8_t t[50];
  assert_int_equal(s.read(0, 50, t), 0);
  // EEPROM area (e-manual "Initial Value" column)
  assert_int_equal(t[0], 12); assert_int_equal(t[1], 0);      // model number 12
  assert_int_equal(t[3], 7);                                  // the ID given
  assert_int_equal(t[4], 1);                                  // 1 Mbps
  assert_int_equal(t[5], 250);                                // 500 us
  assert_int_equal(t[6], 0); assert_int_equal(t[7], 0);       // CW limit 0
  assert_int_equal(t[8], 0xFF); assert_int_equal(t[9], 0x03); // CCW limit 1023
  assert_int_equal(t[11], 70);
  assert_int_equal(t[12], 60);
  assert_int_equal(t[13], 140);
  assert_int_equal(t[14], 0xFF); assert_int_equal(t[15], 0x03);  // max torque 1023
  assert_int_equal(t[16], 2);
  assert_int_equal(t[17], 36); assert_int_equal(t[18], 36);
  // RAM area
  assert_int_equal(t[24], 0);
  assert_int_equal(t[25], 0);
  assert_int_equal(t[26], 1); assert_int_equal(t[27], 1);
  assert_int_equal(t[28], 32); assert_int_equal(t[29], 32);
  assert_int_equal(t[34], 0xFF); assert_int_equal(t[35], 0x03);  // torque limit = max torque
  assert_int_equal(t[42], 120);                                  // 12.0 V
  assert_int_equal(t[44], 0);
  assert_int_equal(t[46], 0);
  assert_int_equal(t[47], 0);
  assert_int_equal(t[48], 32); assert_int_equal(t[49], 0);       // punch 32
  SG_ASSERT_NEAR(s.return_delay_s(), 500e-6, 1e-12);
  // the factory table itself has ID 1
  assert_int_equal(ax12_factory_table()[3], 1);
}

static void goal_follows_present_position_until_written(void** /*state*/) {
  Ax12Servo s(1);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 512);
  s.update(700.2, 0, 0, 0.001);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 700);
  write8(s, SG_AX_ADDR_TORQUE_ENABLE, 1);
  SG_ASSERT_NEAR(s.torque_Nm(700.2, 0), 0.0, 0);  // enabling torque holds the joint
  write16(s, SG_AX_ADDR_GOAL_POSITION, 650);
  s.update(701, 0, 0, 0.001);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 650);  // written: no longer follows
  s.factory_reset();
  s.update(300, 0, 0, 0.001);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 300);
}

static void reads_outside_the_table_are_range_errors(void** /*state*/) {
  const Ax12Servo s(1);
  uint8_t b[4] = {0xAA, 0xAA, 0xAA, 0xAA};
  assert_int_equal(s.read(48, 2, b), 0);
  assert_int_equal(b[0], 32);
  assert_int_equal(s.read(49, 2, b), SG_DXL_ERR_RANGE);
  assert_int_equal(s.read(0, 0, b), SG_DXL_ERR_RANGE);
  assert_int_equal(s.read(200, 1, b), SG_DXL_ERR_RANGE);
}

static void read_only_and_out_of_range_writes_change_nothing(void** /*state*/) {
  Ax12Servo s(1);
  const auto before = s.table();
  write16(s, SG_AX_ADDR_PRESENT_POSITION, 100, SG_DXL_ERR_RANGE);  // read-only
  write16(s, kAxAddrModelNumber, 13, SG_DXL_ERR_RANGE);
  write8(s, kAxAddrRegistered, 1, SG_DXL_ERR_RANGE);
  write8(s, kAxAddrStatusReturnLevel, 3, SG_DXL_ERR_RANGE);        // 0..2
  write8(s, SG_AX_ADDR_ID, 254, SG_DXL_ERR_RANGE);                 // 0..253
  write16(s, kAxAddrPunch, 31, SG_DXL_ERR_RANGE);                  // 32..1023
  write16(s, SG_AX_ADDR_GOAL_POSITION, 1024, SG_DXL_ERR_RANGE);
  write16(s, SG_AX_ADDR_MOVING_SPEED, 1024, SG_DXL_ERR_RANGE);     // joint mode: 0..1023
  write8(s, SG_AX_ADDR_TORQUE_ENABLE, 2, SG_DXL_ERR_RANGE);
  write8(s, kAxAddrCwComplianceSlope, 255, SG_DXL_ERR_RANGE);
  // only the high byte of the goal: 0x04 << 8 | low = out of range
  write8(s, SG_AX_ADDR_GOAL_POSITION + 1, 0x04, SG_DXL_ERR_RANGE);
  // a write whose first register is fine but which runs into a read-only one: nothing written
  const uint8_t run[8] = {0x00, 0x01, 0, 0, 0xFF, 0x03, 0x10, 0x00};  // 30..37
  assert_int_equal(s.write(SG_AX_ADDR_GOAL_POSITION, run, sizeof run), SG_DXL_ERR_RANGE);
  const uint8_t past[2] = {1, 2};
  assert_int_equal(s.write(49, past, 2), SG_DXL_ERR_RANGE);        // past the table
  assert_true(s.table() == before);
  // a valid byte-wise write of the low byte alone
  write8(s, SG_AX_ADDR_GOAL_POSITION, 0x10);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 0x0210);
}

static void goal_outside_angle_limits_sets_bit_1_and_is_clamped(void** /*state*/) {
  Ax12Servo s = enabled_servo();
  write16(s, kAxAddrCwAngleLimit, 200);
  write16(s, SG_AX_ADDR_GOAL_POSITION, 100, SG_DXL_ERR_ANGLE);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 100);  // written
  // the motion goes to 200: at 150 the error is +50 CCW, beyond the slope -> full cap
  SG_ASSERT_NEAR(s.torque_Nm(150, 0), kStall, 1e-12);
  SG_ASSERT_NEAR(s.torque_Nm(200.5, 0), 0.0, 0);            // within the margin of 200
}

static void lock_protects_eeprom_until_power_cycle(void** /*state*/) {
  Ax12Servo s(1);
  write8(s, kAxAddrLock, 1);
  write8(s, SG_AX_ADDR_ID, 9, SG_DXL_ERR_RANGE);
  write8(s, SG_AX_ADDR_RETURN_DELAY, 0, SG_DXL_ERR_RANGE);
  write8(s, SG_AX_ADDR_TORQUE_ENABLE, 1);                   // RAM still writable
  write8(s, kAxAddrLock, 0, SG_DXL_ERR_RANGE);
  assert_int_equal(s.id(), 1);
}

static void reg_write_then_action(void** /*state*/) {
  Ax12Servo s(1);
  const uint8_t g[2] = {0x58, 0x02};  // 600
  assert_int_equal(s.reg_write(SG_AX_ADDR_GOAL_POSITION, g, 2), 0);
  assert_int_equal(s.byte(kAxAddrRegistered), 1);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 512);
  assert_int_equal(s.action(), 0);
  assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), 600);
  assert_int_equal(s.byte(kAxAddrRegistered), 0);
  assert_int_equal(s.action(), SG_DXL_ERR_INSTRUCTION);     // nothing registered
  const uint8_t bad[1] = {5};
  assert_int_equal(s.reg_write(kAxAddrStatusReturnLevel, bad, 1), SG_DXL_ERR_RANGE);
  assert_int_equal(s.byte(kAxAddrRegistered), 0);
}

static void factory_reset_restores_id_1_and_defaults(void** /*state*/) {
  Ax12Servo s(6);
  write8(s, SG_AX_ADDR_RETURN_DELAY, 0);
  write8(s, kAxAddrStatusReturnLevel, 1);
  write8(s, SG_AX_ADDR_TORQUE_ENABLE, 1);
  s.factory_reset();
  assert_int_equal(s.id(), 1);
  assert_int_equal(s.byte(SG_AX_ADDR_RETURN_DELAY), 250);
  assert_int_equal(s.status_return_level(), 2);
  assert_int_equal(s.byte(SG_AX_ADDR_TORQUE_ENABLE), 0);
}

static void torque_follows_margin_punch_slope_by_hand(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  // inside the margin (1 unit): no torque, both sides, including the boundary
  SG_ASSERT_NEAR(s.torque_Nm(511.5, 0), 0.0, 0);
  SG_ASSERT_NEAR(s.torque_Nm(511.0, 0), 0.0, 0);
  SG_ASSERT_NEAR(s.torque_Nm(513.0, 0), 0.0, 0);
  // e = +10 (CCW): 1.5 (32/1023 + 9/32) = 0.468795821 N m
  SG_ASSERT_NEAR(s.torque_Nm(502, 0), 0.46879582111, 1e-9);
  // e = -18 (CW): -1.5 (32/1023 + 17/32) = -0.843795821 N m
  SG_ASSERT_NEAR(s.torque_Nm(530, 0), -0.84379582111, 1e-9);
  // just past the margin: the punch alone
  SG_ASSERT_NEAR(s.torque_Nm(511.0 - 1e-9, 0), kPunchFrac * kStall, 1e-9);
  // beyond margin + slope: the cap (torque limit 1023 = stall)
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), kStall, 1e-12);
  SG_ASSERT_NEAR(s.torque_Nm(700, 0), -kStall, 1e-12);
  // the slope's 7 steps: 25 -> representative 16: 1.5 (32/1023 + 9/16) = 0.890670821
  write8(s, kAxAddrCcwComplianceSlope, 25);
  SG_ASSERT_NEAR(s.torque_Nm(502, 0), 0.89067082111, 1e-9);
  assert_int_equal(s.byte(kAxAddrCcwComplianceSlope), 25);  // the table keeps the value written
  // the CW side is unaffected
  SG_ASSERT_NEAR(s.torque_Nm(530, 0), -0.84379582111, 1e-9);
  // a wider CCW margin (5): e = 4 -> 0; e = 10 -> 1.5 (32/1023 + 5/16) = 0.515670821
  write8(s, kAxAddrCcwComplianceMargin, 5);
  SG_ASSERT_NEAR(s.torque_Nm(508, 0), 0.0, 0);
  SG_ASSERT_NEAR(s.torque_Nm(502, 0), 1.5 * (32.0 / 1023 + 5.0 / 16), 1e-12);
  SG_ASSERT_NEAR(s.torque_Nm(502, 0), 0.51567082111, 1e-9);
  // the stiffness the firmware assumes (hand_config.c: about 9 N m/rad): d tau / d e on the slope
  Ax12Servo k = enabled_servo(512);
  const double kslope = (k.torque_Nm(500, 0) - k.torque_Nm(505, 0)) / (5 * SG_AX_RAD_PER_UNIT);
  SG_ASSERT_NEAR(kslope, 1.5 / (32 * 0.0051182676), 1e-6);   // 9.158 N m/rad
}

static void torque_saturates_at_limit_and_max_torque(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 300);
  // e = +22: slope says 1.5 (32/1023 + 21/32) = 1.0313 N m; the cap is 300/1023 1.5 = 0.439883
  SG_ASSERT_NEAR(s.torque_Nm(490, 0), 0.43988269795, 1e-9);
  SG_ASSERT_NEAR(s.torque_Nm(534, 0), -0.43988269795, 1e-9);
  // below the cap the slope still rules: e = +5 -> 1.5 (32/1023 + 4/32) = 0.234421
  SG_ASSERT_NEAR(s.torque_Nm(507, 0), 1.5 * (32.0 / 1023 + 4.0 / 32), 1e-12);
  // max torque below the limit caps too: 200/1023 1.5 = 0.293255
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 1023);
  write16(s, kAxAddrMaxTorque, 200);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), 0.29325513196, 1e-9);
  // a torque limit below the punch: the limit wins even just past the margin
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 10);
  SG_ASSERT_NEAR(s.torque_Nm(510, 0), 10.0 / 1023 * 1.5, 1e-12);
  // torque limit 0 or torque off: nothing
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 0);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), 0.0, 0);
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 1023);
  write8(s, SG_AX_ADDR_TORQUE_ENABLE, 0);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), 0.0, 0);
}

static void torque_speed_line_of_the_motor(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  const double w_nl = 59.0 * 2 * M_PI / 60.0;              // 6.1785 rad/s, e-manual 59 rpm
  const double u = 1.0 / 0.0051182676;                       // units per rad
  SG_ASSERT_NEAR(s.params().no_load_speed_rad_s, w_nl, 1e-9);
  // full drive CCW (e = +112): at half the no-load speed CCW, half the stall torque
  SG_ASSERT_NEAR(s.torque_Nm(400, 0.5 * w_nl * u), 0.75, 1e-6);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0.25 * w_nl * u), 1.125, 1e-6);
  // at and beyond the no-load speed: nothing
  SG_ASSERT_NEAR(s.torque_Nm(400, w_nl * u), 0.0, 1e-6);
  SG_ASSERT_NEAR(s.torque_Nm(400, 1.5 * w_nl * u), 0.0, 0);
  // driven backwards (moving CW while pushing CCW): the line allows more, the cap holds at stall
  SG_ASSERT_NEAR(s.torque_Nm(400, -0.5 * w_nl * u), kStall, 1e-12);
  // CW drive at CW speed
  SG_ASSERT_NEAR(s.torque_Nm(700, -0.5 * w_nl * u), -0.75, 1e-6);
  // with the slope below the line the slope rules: e = +10 at 0.5 w_nl: min(0.46880, 0.75)
  SG_ASSERT_NEAR(s.torque_Nm(502, 0.5 * w_nl * u), 0.46879582111, 1e-9);
  // moving speed 100 x 0.111 rpm = 1.16239 rad/s becomes the speed limit
  write16(s, SG_AX_ADDR_MOVING_SPEED, 100);
  const double w_ms = 100 * 0.111 * 2 * M_PI / 60.0;
  SG_ASSERT_NEAR(s.torque_Nm(400, 0.5 * w_ms * u), 0.75, 1e-6);
}

static void update_encodes_position_speed_load(void** /*state*/) {
  Ax12Servo s = enabled_servo();
  const double u = 1.0 / 0.0051182676;
  s.update(700.4, -2.0 * u, -0.6, 0.001);
  assert_int_equal(s.word(SG_AX_ADDR_PRESENT_POSITION), 700);
  // |2 rad/s| / (0.111 rpm = 0.0116239 rad/s) = 172.06 -> 172, CW -> bit 10: 1196
  assert_int_equal(s.word(kAxAddrPresentSpeed), 172 | 1024);
  // 0.6 / 1.5 1023 = 409.2 -> 409, CW (negative) -> 1433
  assert_int_equal(s.word(SG_AX_ADDR_PRESENT_LOAD), 409 | 1024);
  assert_int_equal(s.byte(kAxAddrMoving), 1);
  assert_int_equal(s.byte(kAxAddrPresentVoltage), 120);
  assert_int_equal(s.byte(kAxAddrPresentTemperature), 32);
  s.update(-3.0, 0.0, 0.3, 0.001);
  assert_int_equal(s.word(SG_AX_ADDR_PRESENT_POSITION), 0);  // clamped
  assert_int_equal(s.word(kAxAddrPresentSpeed), 0);
  assert_int_equal(s.word(SG_AX_ADDR_PRESENT_LOAD), 205);    // 204.6 -> 205, CCW
  assert_int_equal(s.byte(kAxAddrMoving), 0);
  s.update(2000.0, 0.0, 0.0, 0.001);
  assert_int_equal(s.word(SG_AX_ADDR_PRESENT_POSITION), 1023);
#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
  // the firmware's decoding (servo_map.c, a second implementation of the convention) reads back
  // what the device encoded, within one unit of 1.5/1023 N m
  const sg_servo_joint_cfg_t cfg = {1, 512u, 9.0f, 1.5f, 2.0f};
  s.update(600.0, 0.0, -0.6, 0.001);
  SG_ASSERT_NEAR(sg_servo_load_to_Nm(&cfg, s.word(SG_AX_ADDR_PRESENT_LOAD)), -0.6, 1.5 / 1023);
  s.update(600.0, 0.0, 1.2, 0.001);
  SG_ASSERT_NEAR(sg_servo_load_to_Nm(&cfg, s.word(SG_AX_ADDR_PRESENT_LOAD)), 1.2, 1.5 / 1023);
  SG_ASSERT_NEAR(sg_servo_units_to_rad(&cfg, s.word(SG_AX_ADDR_PRESENT_POSITION)), 88 * 0.0051182676, 1e-6);
#endif
}

static void overload_after_time_at_max_torque_then_alarm_shutdown(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  const double t_ol = s.params().overload_time_s;
  SG_ASSERT_NEAR(t_ol, 1.0, 0);
  // stalled against an obstacle at 400: full torque (the max torque, 1023)
  const double tau = s.torque_Nm(400, 0);
  SG_ASSERT_NEAR(tau, kStall, 1e-12);
  for (int i = 0; i < 9; ++i) s.update(400, 0, tau, 0.1);    // 0.9 s
  assert_int_equal(s.status_error(), 0);
  s.update(400, 0, tau, 0.1);                                 // 1.0 s
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
  // alarm shutdown (36 includes bit 5): torque limit 0, torque off
  assert_true(s.shut_down());
  assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), 0);
  assert_int_equal(s.byte(SG_AX_ADDR_TORQUE_ENABLE), 1);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), 0.0, 0);
  // still latched while shut down
  s.update(400, 0, 0.0, 0.1);
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
  // writing a non-zero torque limit lets it run again and clears the detected overload
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 1023);
  assert_false(s.shut_down());
  assert_int_equal(s.status_error(), 0);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), kStall, 1e-12);
}

static void overload_needs_the_time_without_a_break(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  for (int i = 0; i < 6; ++i) s.update(400, 0, kStall, 0.1);   // 0.6 s at the ceiling
  s.update(400, 0, 0.9 * kStall, 0.1);                         // a break below it
  for (int i = 0; i < 6; ++i) s.update(400, 0, kStall, 0.1);   // 0.6 s again: 1.2 s in all
  assert_int_equal(s.status_error(), 0);
  for (int i = 0; i < 4; ++i) s.update(400, 0, kStall, 0.1);   // 1.0 s in a row
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
}

static void saturation_at_the_torque_limit_is_no_overload(void** /*state*/) {
  // The firmware's normal operating point (servo_map.h): the torque limit sets the torque.
  Ax12Servo s = enabled_servo(512);
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 500);
  const double tau = s.torque_Nm(400, 0);
  SG_ASSERT_NEAR(tau, 500.0 / 1023 * 1.5, 1e-12);
  for (int i = 0; i < 50; ++i) s.update(400, 0, tau, 0.1);  // 5 s
  assert_int_equal(s.status_error(), 0);
  assert_false(s.shut_down());
}

static void overload_without_shutdown_clears_when_the_load_drops(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  write8(s, kAxAddrAlarmShutdown, SG_DXL_ERR_OVERHEAT);    // overload not in the mask
  for (int i = 0; i < 11; ++i) s.update(400, 0, kStall, 0.1);
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
  assert_false(s.shut_down());
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), kStall, 1e-12);
  s.update(500, 0, 0.2, 0.1);
  assert_int_equal(s.status_error(), 0);
}

static void forced_overload_holds_torque_off(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  s.force_overload(true);
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
  assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), 0);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), 0.0, 0);
  // the firmware re-writes the torque limit: the condition persists, the servo trips again
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 800);
  assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), 0);
  assert_true(s.shut_down());
  s.update(400, 0, 0.0, 0.001);
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
  // released: still shut down (latched) until the torque limit is written again
  s.force_overload(false);
  s.update(400, 0, 0.0, 0.001);
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERLOAD);
  assert_true(s.shut_down());
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 800);
  assert_int_equal(s.status_error(), 0);
  SG_ASSERT_NEAR(s.torque_Nm(400, 0), 800.0 / 1023 * 1.5, 1e-12);
}

static void overheat_and_voltage_bits(void** /*state*/) {
  Ax12Servo s = enabled_servo(512);
  s.set_supply_voltage(5.5);                                  // below 6.0 V (addr 12 = 60)
  s.update(512, 0, 0, 0.001);
  assert_int_equal(s.status_error(), SG_DXL_ERR_VOLTAGE);
  assert_false(s.shut_down());                                // not in the factory mask 36
  s.set_supply_voltage(12.0);
  s.set_temperature(71.0);                                    // above 70 (addr 11)
  s.update(512, 0, 0, 0.001);
  assert_int_equal(s.status_error(), SG_DXL_ERR_OVERHEAT);
  assert_true(s.shut_down());                                 // bit 2 is in 36
  assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), 0);
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 1023);                  // still hot: trips again
  assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), 0);
  s.set_temperature(40.0);
  s.update(512, 0, 0, 0.001);
  write16(s, SG_AX_ADDR_TORQUE_LIMIT, 1023);
  assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), 1023);
  assert_int_equal(s.status_error(), 0);
}

static void reflected_inertia_is_the_documented_number(void** /*state*/) {
  const Ax12Params p;
  // N^2 J_m = 254^2 x 1.0e-8 kg m^2 (ax12_servo.hpp)
  SG_ASSERT_NEAR(p.reflected_inertia_kg_m2, 64516.0 * 1.0e-8, 1e-15);
  SG_ASSERT_NEAR(p.stall_torque_Nm, 1.5, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(factory_table_matches_the_emanual),
      cmocka_unit_test(goal_follows_present_position_until_written),
      cmocka_unit_test(reads_outside_the_table_are_range_errors),
      cmocka_unit_test(read_only_and_out_of_range_writes_change_nothing),
      cmocka_unit_test(goal_outside_angle_limits_sets_bit_1_and_is_clamped),
      cmocka_unit_test(lock_protects_eeprom_until_power_cycle),
      cmocka_unit_test(reg_write_then_action),
      cmocka_unit_test(factory_reset_restores_id_1_and_defaults),
      cmocka_unit_test(torque_follows_margin_punch_slope_by_hand),
      cmocka_unit_test(torque_saturates_at_limit_and_max_torque),
      cmocka_unit_test(torque_speed_line_of_the_motor),
      cmocka_unit_test(update_encodes_position_speed_load),
      cmocka_unit_test(overload_after_time_at_max_torque_then_alarm_shutdown),
      cmocka_unit_test(overload_needs_the_time_without_a_break),
      cmocka_unit_test(saturation_at_the_torque_limit_is_no_overload),
      cmocka_unit_test(overload_without_shutdown_clears_when_the_load_drops),
      cmocka_unit_test(forced_overload_holds_torque_off),
      cmocka_unit_test(overheat_and_voltage_bits),
      cmocka_unit_test(reflected_inertia_is_the_documented_number),
  };
  return cmocka_run_group_tests_name("plant/ax12_servo", tests, nullptr, nullptr);
}
