// Tests for plant/dynamixel_bus_device: replies compared byte for byte with packets written out
// by hand from ROBOTIS Protocol 1.0 (FF FF ID LEN INSTR|ERR PARAM... CHK, LEN = params + 2,
// CHK = ~(ID + LEN + INSTR + sum) & 0xFF; each checksum's sum is in the comment), fragmentation
// byte by byte, resync after garbage and bad lengths, the checksum-error reply (bit 4) and none
// for broadcast, instruction/range errors, the sync write's effect and its time record, reg write
// + action, factory reset, status return levels 0/1, the return delay in the reply time; and the
// firmware's own bus driver (dynamixel.c, a second implementation) running its start-up,
// sync writes and round-robin reads against the device.
#include "sg_test.hpp"

#include "softgrasp/plant/dynamixel_bus_device.hpp"

using namespace softgrasp::plant;
using Bytes = std::vector<uint8_t>;

namespace {

void feed(DynamixelBusDevice& d, const Bytes& b, double t) { d.feed(b.data(), b.size(), t); }

void assert_bytes(const Bytes& got, const Bytes& want) {
  if (got != want) {
    std::string g, w;
    char buf[4];
    for (uint8_t x : got) { std::snprintf(buf, sizeof buf, "%02X ", x); g += buf; }
    for (uint8_t x : want) { std::snprintf(buf, sizeof buf, "%02X ", x); w += buf; }
    fail_msg("bytes differ:\n  got  %s\n  want %s", g.c_str(), w.c_str());
  }
}

// Bus of servos 1, 2, 4 with their factory tables.
struct Fixture {
  DynamixelBusDevice bus;
  Fixture() {
    bus.add_servo(1);
    bus.add_servo(2);
    bus.add_servo(4);
  }
};

const Bytes kPing1 = {0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};        // 1+2+1 = 0x04 -> FB
const Bytes kStatusOk1 = {0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC};    // 1+2+0 = 0x03 -> FC

}  // namespace

static void ping_and_status_packet_by_hand(void** /*state*/) {
  Fixture fx;
  feed(fx.bus, kPing1, 1.0);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, kStatusOk1);
  assert_int_equal(r[0].id, 1);
  // factory return delay 250 x 2 us = 500 us after the packet
  SG_ASSERT_NEAR(r[0].send_at_s, 1.0 + 500e-6, 1e-12);
  assert_int_equal(fx.bus.counters().pings, 1);
  assert_int_equal(fx.bus.counters().packets, 1);
  // the shared builder agrees with the hand bytes
  assert_bytes(dxl_status_packet(1, 0, nullptr, 0), kStatusOk1);
}

static void read_six_bytes_at_36_from_id_4_by_hand(void** /*state*/) {
  Fixture fx;
  // present position 500 = 0x01F4, speed 0, load +0.3 N m -> 0.3/1.5 1023 = 204.6 -> 205 = 0xCD
  fx.bus.servo(4)->update(500, 0, 0.3, 0.001);
  // READ (02) addr 0x24 len 6 to ID 4: 04+04+02+24+06 = 0x34 -> CB
  feed(fx.bus, {0xFF, 0xFF, 0x04, 0x04, 0x02, 0x24, 0x06, 0xCB}, 2.0);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  // status: LEN 8, err 0, F4 01 00 00 CD 00: 04+08+00+F4+01+CD = 0x1CE -> CE -> 31
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x04, 0x08, 0x00, 0xF4, 0x01, 0x00, 0x00, 0xCD, 0x00, 0x31});
  assert_int_equal(fx.bus.counters().reads, 1);
}

static void write_goal_as_in_the_emanual(void** /*state*/) {
  Fixture fx;
  // WRITE goal (0x1E) = 512 (00 02) to ID 1: 01+05+03+1E+00+02 = 0x29 -> D6
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x05, 0x03, 0x1E, 0x00, 0x02, 0xD6}, 0.5);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, kStatusOk1);
  assert_int_equal(fx.bus.servo(1)->word(SG_AX_ADDR_GOAL_POSITION), 512);
  // WRITE goal 0x0150 = 336: 01+05+03+1E+50+01 = 0x78 -> 87
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x05, 0x03, 0x1E, 0x50, 0x01, 0x87}, 0.6);
  assert_int_equal(fx.bus.take_replies().size(), 1);
  assert_int_equal(fx.bus.servo(1)->word(SG_AX_ADDR_GOAL_POSITION), 0x150);
  assert_int_equal(fx.bus.counters().writes, 2);
}

static void byte_by_byte_fragmentation(void** /*state*/) {
  Fixture fx;
  fx.bus.servo(4)->update(500, 0, 0.3, 0.001);
  const Bytes rd = {0xFF, 0xFF, 0x04, 0x04, 0x02, 0x24, 0x06, 0xCB};
  for (size_t i = 0; i < rd.size(); ++i) {
    assert_false(fx.bus.has_replies());
    fx.bus.feed(&rd[i], 1, 3.0 + 1e-5 * (double)i);
  }
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x04, 0x08, 0x00, 0xF4, 0x01, 0x00, 0x00, 0xCD, 0x00, 0x31});
  // the reply is due a return delay after the LAST byte
  SG_ASSERT_NEAR(r[0].send_at_s, 3.0 + 7e-5 + 500e-6, 1e-12);
  // two packets in one chunk: both answered, in order
  Bytes two = kPing1;
  two.insert(two.end(), rd.begin(), rd.end());
  feed(fx.bus, two, 4.0);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 2);
  assert_int_equal(r[0].id, 1);
  assert_int_equal(r[1].id, 4);
}

static void resync_after_garbage_and_bad_length(void** /*state*/) {
  Fixture fx;
  // garbage, a lone FF, then FF FF FF (an extra header byte) before the ping's ID
  Bytes g = {0x00, 0x13, 0xFF, 0x42, 0x7E, 0xFF};
  g.insert(g.end(), kPing1.begin(), kPing1.end());
  feed(fx.bus, g, 1.0);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, kStatusOk1);
  assert_int_equal(fx.bus.counters().bad_packets, 0);
  assert_true(fx.bus.counters().skipped_bytes >= 4);
  // LEN 1 (< 2): dropped; the ping after it is answered
  Bytes b = {0xFF, 0xFF, 0x01, 0x01};
  b.insert(b.end(), kPing1.begin(), kPing1.end());
  feed(fx.bus, b, 2.0);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, kStatusOk1);
  assert_int_equal(fx.bus.counters().bad_length, 1);
  assert_int_equal(fx.bus.counters().bad_packets, 1);
}

static void checksum_error_gets_bit_4_but_not_for_broadcast(void** /*state*/) {
  Fixture fx;
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFA}, 1.0);  // ping, checksum off by one
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  // FF FF 01 02 10 CHK: 01+02+10 = 0x13 -> EC
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x10, 0xEC});
  // a corrupted write: nothing written, bit 4
  feed(fx.bus, {0xFF, 0xFF, 0x02, 0x05, 0x03, 0x1E, 0x00, 0x02, 0x00}, 1.1);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x02, 0x02, 0x10, 0xEB});  // 02+02+10 = 0x14 -> EB
  assert_int_equal(fx.bus.servo(2)->word(SG_AX_ADDR_GOAL_POSITION), 512);  // factory value kept
  // broadcast with a bad checksum, and an unknown ID: silence
  feed(fx.bus, {0xFF, 0xFF, 0xFE, 0x02, 0x05, 0x00}, 1.2);
  feed(fx.bus, {0xFF, 0xFF, 0x09, 0x02, 0x01, 0x00}, 1.3);
  assert_false(fx.bus.has_replies());
  assert_int_equal(fx.bus.counters().bad_checksum, 4);
  assert_int_equal(fx.bus.counters().bad_packets, 4);
}

static void instruction_and_range_errors(void** /*state*/) {
  Fixture fx;
  // unknown instruction 07: 01+02+07 = 0x0A -> F5; reply err 0x40: 01+02+40 = 0x43 -> BC
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x02, 0x07, 0xF5}, 1.0);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC});
  // read 10 bytes at 45 (past 49): 01+04+02+2D+0A = 0x3E -> C1; reply err 08: 01+02+08 -> F4
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x04, 0x02, 0x2D, 0x0A, 0xC1}, 1.1);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4});
  // read with one parameter only: 01+03+02+24 = 0x2A -> D5; instruction error
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x03, 0x02, 0x24, 0xD5}, 1.2);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC});
  // write to present position (read-only): 01+05+03+24+00+01 = 0x2E -> D1; range error
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x05, 0x03, 0x24, 0x00, 0x01, 0xD1}, 1.3);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4});
  // the persistent overload bit is ORed into every status packet: 01+02+20 = 0x23 -> DC
  fx.bus.servo(1)->force_overload(true);
  feed(fx.bus, kPing1, 1.4);
  r = fx.bus.take_replies();
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x20, 0xDC});
}

static void sync_write_sets_every_servo_and_records_its_time(void** /*state*/) {
  Fixture fx;
  fx.bus.keep_sync_write_times(2);
  std::vector<SyncWriteEvent> events;
  fx.bus.set_sync_write_hook([&](const SyncWriteEvent& e) { events.push_back(e); });
  // SYNC WRITE at 0x1E, L = 6: ID 1 goal 0x0200 speed 0 limit 0x0150; ID 2 goal 0x0100 speed 0
  // limit 0x03FF. LEN = 2 + 2 x 7 + 2 = 0x12. Sum FE+12+83+1E+06+01+00+02+00+00+50+01+02+00+01+
  // 00+00+FF+03 = 0x310 -> 10 -> EF
  const Bytes sw = {0xFF, 0xFF, 0xFE, 0x12, 0x83, 0x1E, 0x06, 0x01, 0x00, 0x02, 0x00, 0x00, 0x50, 0x01,
                    0x02, 0x00, 0x01, 0x00, 0x00, 0xFF, 0x03, 0xEF};
  feed(fx.bus, sw, 5.0);
  assert_false(fx.bus.has_replies());  // never a status packet
  assert_int_equal(fx.bus.servo(1)->word(SG_AX_ADDR_GOAL_POSITION), 0x200);
  assert_int_equal(fx.bus.servo(1)->word(SG_AX_ADDR_TORQUE_LIMIT), 0x150);
  assert_int_equal(fx.bus.servo(2)->word(SG_AX_ADDR_GOAL_POSITION), 0x100);
  assert_int_equal(fx.bus.servo(2)->word(SG_AX_ADDR_TORQUE_LIMIT), 0x3FF);
  assert_int_equal(fx.bus.servo(4)->word(SG_AX_ADDR_GOAL_POSITION), 512);  // not addressed
  assert_int_equal(events.size(), 1);
  SG_ASSERT_NEAR(events[0].t_s, 5.0, 0);
  assert_int_equal(events[0].addr, 0x1E);
  assert_int_equal(events[0].len, 6);
  assert_true(events[0].ids == (std::vector<uint8_t>{1, 2}));
  feed(fx.bus, sw, 5.001);
  feed(fx.bus, sw, 5.002);
  assert_int_equal(fx.bus.counters().sync_writes, 3);
  assert_int_equal(fx.bus.sync_write_times().size(), 2);  // capacity 2: the last two
  SG_ASSERT_NEAR(fx.bus.sync_write_times()[0], 5.001, 0);
  SG_ASSERT_NEAR(fx.bus.sync_write_times()[1], 5.002, 0);
#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
  // the firmware's packet builder (dynamixel.c) produces exactly these bytes
  uint8_t buf[64];
  const uint8_t ids[2] = {1, 2};
  const uint8_t data[12] = {0x00, 0x02, 0x00, 0x00, 0x50, 0x01, 0x00, 0x01, 0x00, 0x00, 0xFF, 0x03};
  const size_t n = sg_dxl_build_sync_write(buf, sizeof buf, 0x1E, 6, ids, data, 2);
  assert_bytes(Bytes(buf, buf + n), sw);
#endif
  // a sync write whose blocks do not divide: dropped, no effect
  // (L = 2, one byte left over): FE+05+83+1E+02+01 = 0x1A7 -> A7 -> 58
  feed(fx.bus, {0xFF, 0xFF, 0xFE, 0x05, 0x83, 0x1E, 0x02, 0x01, 0x58}, 6.0);
  assert_int_equal(fx.bus.servo(1)->word(SG_AX_ADDR_GOAL_POSITION), 0x200);
  assert_int_equal(fx.bus.counters().instruction_errors, 1);
  assert_int_equal(fx.bus.counters().bad_packets, 0);
  assert_int_equal(events.size(), 3);
}

static void broadcast_write_reg_write_and_action(void** /*state*/) {
  Fixture fx;
  // broadcast WRITE torque enable = 1: FE+04+03+18+01 = 0x11E -> 1E -> E1; no reply
  feed(fx.bus, {0xFF, 0xFF, 0xFE, 0x04, 0x03, 0x18, 0x01, 0xE1}, 1.0);
  assert_false(fx.bus.has_replies());
  for (uint8_t id : {1, 2, 4}) assert_int_equal(fx.bus.servo(id)->byte(SG_AX_ADDR_TORQUE_ENABLE), 1);
  // REG WRITE goal 0x0300 to ID 2: 02+05+04+1E+00+03 = 0x2C -> D3; reply ok (02+02 -> FB)
  feed(fx.bus, {0xFF, 0xFF, 0x02, 0x05, 0x04, 0x1E, 0x00, 0x03, 0xD3}, 1.1);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x02, 0x02, 0x00, 0xFB});
  assert_int_equal(fx.bus.servo(2)->word(SG_AX_ADDR_GOAL_POSITION), 512);
  assert_int_equal(fx.bus.servo(2)->byte(kAxAddrRegistered), 1);
  // broadcast ACTION: FE+02+05 = 0x105 -> 05 -> FA
  feed(fx.bus, {0xFF, 0xFF, 0xFE, 0x02, 0x05, 0xFA}, 1.2);
  assert_false(fx.bus.has_replies());
  assert_int_equal(fx.bus.servo(2)->word(SG_AX_ADDR_GOAL_POSITION), 0x300);
  assert_int_equal(fx.bus.servo(2)->byte(kAxAddrRegistered), 0);
  // ACTION to ID 1 with nothing registered: 01+02+05 = 08 -> F7; instruction error (-> BC)
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x02, 0x05, 0xF7}, 1.3);
  r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC});
  assert_int_equal(fx.bus.counters().reg_writes, 1);
  assert_int_equal(fx.bus.counters().actions, 2);
}

static void factory_reset_answers_then_servo_is_id_1(void** /*state*/) {
  DynamixelBusDevice bus;
  bus.add_servo(5);
  // write return delay 0 to ID 5: 05+04+03+05+00 = 0x11 -> EE
  feed(bus, {0xFF, 0xFF, 0x05, 0x04, 0x03, 0x05, 0x00, 0xEE}, 1.0);
  auto r = bus.take_replies();
  SG_ASSERT_NEAR(r.at(0).send_at_s, 1.0, 0);  // the new delay (0) already applies to this reply
  // RESET (06) to ID 5: 05+02+06 = 0x0D -> F2; reply from 5 (05+02 = 07 -> F8)
  feed(bus, {0xFF, 0xFF, 0x05, 0x02, 0x06, 0xF2}, 2.0);
  r = bus.take_replies();
  assert_int_equal(r.size(), 1);
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x05, 0x02, 0x00, 0xF8});
  SG_ASSERT_NEAR(r[0].send_at_s, 2.0 + 500e-6, 1e-12);  // factory delay again
  assert_true(bus.servo(5) == nullptr);
  assert_true(bus.servo(1) != nullptr);
  feed(bus, kPing1, 3.0);
  assert_bytes(bus.take_replies().at(0).bytes, kStatusOk1);
  assert_int_equal(bus.counters().resets, 1);
}

static void status_return_levels_0_and_1(void** /*state*/) {
  Fixture fx;
  // level 0 on ID 1: WRITE 0x10 = 0: 01+04+03+10+00 = 0x18 -> E7 (no reply: level 0 in force)
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x04, 0x03, 0x10, 0x00, 0xE7}, 1.0);
  assert_false(fx.bus.has_replies());
  assert_int_equal(fx.bus.servo(1)->status_return_level(), 0);
  const Bytes read1 = {0xFF, 0xFF, 0x01, 0x04, 0x02, 0x24, 0x02, 0xD2};  // 01+04+02+24+02 = 0x2D -> D2
  feed(fx.bus, read1, 1.1);
  assert_false(fx.bus.has_replies());  // level 0: no READ reply
  feed(fx.bus, kPing1, 1.2);
  assert_int_equal(fx.bus.take_replies().size(), 1);  // PING always
  // level 1: WRITE 0x10 = 1: 01+04+03+10+01 = 0x19 -> E6
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x04, 0x03, 0x10, 0x01, 0xE6}, 1.3);
  assert_false(fx.bus.has_replies());  // level 1: writes unanswered
  feed(fx.bus, read1, 1.4);
  auto r = fx.bus.take_replies();
  assert_int_equal(r.size(), 1);
  // 512 = 00 02: 01+04+00+00+02 = 07 -> F8
  assert_bytes(r[0].bytes, {0xFF, 0xFF, 0x01, 0x04, 0x00, 0x00, 0x02, 0xF8});
  feed(fx.bus, kPing1, 1.5);
  assert_int_equal(fx.bus.take_replies().size(), 1);
  // a checksum error under level 1 claiming a WRITE: not answered; claiming a READ: answered
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x04, 0x03, 0x10, 0x01, 0x00}, 1.6);
  assert_false(fx.bus.has_replies());
  feed(fx.bus, {0xFF, 0xFF, 0x01, 0x04, 0x02, 0x24, 0x02, 0x00}, 1.7);
  assert_int_equal(fx.bus.take_replies().size(), 1);
  // the other servos still answer everything
  feed(fx.bus, {0xFF, 0xFF, 0x02, 0x05, 0x03, 0x1E, 0x00, 0x02, 0xD5}, 1.8);  // 02+05+03+1E+02 = 0x2A -> D5
  assert_int_equal(fx.bus.take_replies().size(), 1);
}

static void return_delay_sets_the_reply_time(void** /*state*/) {
  Fixture fx;
  // WRITE return delay 10 (20 us) to ID 4: 04+04+03+05+0A = 0x1A -> E5
  feed(fx.bus, {0xFF, 0xFF, 0x04, 0x04, 0x03, 0x05, 0x0A, 0xE5}, 1.0);
  auto r = fx.bus.take_replies();
  SG_ASSERT_NEAR(r.at(0).send_at_s, 1.0 + 20e-6, 1e-12);
  // PING 4 (04+02+01 = 07 -> F8) and PING 1 in one chunk at t = 2: due at +20 us and +500 us
  Bytes two = {0xFF, 0xFF, 0x04, 0x02, 0x01, 0xF8};
  two.insert(two.end(), kPing1.begin(), kPing1.end());
  feed(fx.bus, two, 2.0);
  assert_int_equal(fx.bus.take_due_replies(2.0 + 10e-6).size(), 0);
  r = fx.bus.take_due_replies(2.0 + 100e-6);
  assert_int_equal(r.size(), 1);
  assert_int_equal(r[0].id, 4);
  SG_ASSERT_NEAR(r[0].send_at_s, 2.0 + 20e-6, 1e-12);
  r = fx.bus.take_due_replies(2.001);
  assert_int_equal(r.size(), 1);
  assert_int_equal(r[0].id, 1);
  assert_false(fx.bus.has_replies());
  // 12 bytes at 1 Mbps, 8N1: 120 us on the wire
  SG_ASSERT_NEAR(fx.bus.wire_time_s(12), 120e-6, 1e-15);
}

static void duplicate_and_bad_ids_are_refused(void** /*state*/) {
  Fixture fx;
  bool threw = false;
  try { fx.bus.add_servo(2); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  threw = false;
  try { fx.bus.add_servo(254); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
// The firmware's finger-bus driver against the device: start-up writes (return delay 0, torque
// on), then sync writes of goal/limit and round-robin reads whose positions are what the device
// reports.
static void firmware_bus_driver_against_the_device(void** /*state*/) {
  DynamixelBusDevice dev;
  const sg_dxl_bus_cfg_t cfg = {{4, 5, 6}, 1, 3, 200};  // moving speed 200 x 0.111 rpm
  const uint16_t pos[3] = {300, 512, 701};
  for (int i = 0; i < 3; ++i) {
    dev.add_servo(cfg.ids[i]).update(pos[i], 0, 0.15 * (i + 1), 0.001);
  }
  sg_dxl_bus_t bus;
  sg_dxl_bus_init(&bus);
  const uint16_t goal[3] = {320, 500, 690}, limit[3] = {100, 200, 300};
  uint8_t tx[SG_DXL_TX_MAX];
  for (uint32_t now = 100; now < 140; ++now) {
    const size_t n = sg_dxl_bus_tick(&bus, &cfg, now, true, goal, limit, tx, sizeof tx);
    if (!n) continue;
    dev.feed(tx, n, now * 1e-3);
    for (const TimedReply& r : dev.take_replies()) sg_dxl_bus_rx(&bus, &cfg, r.bytes.data(), r.bytes.size());
  }
  assert_true(bus.running);
  assert_true(sg_dxl_bus_positions_valid(&bus));
  assert_int_equal(bus.faults, 0);
  assert_int_equal(bus.n_timeouts, 0);
  assert_int_equal(bus.n_bad_checksum, 0);
  for (int i = 0; i < 3; ++i) {
    const Ax12Servo& s = *dev.servo(cfg.ids[i]);
    assert_int_equal(s.byte(SG_AX_ADDR_RETURN_DELAY), 0);
    assert_int_equal(s.byte(SG_AX_ADDR_TORQUE_ENABLE), 1);
    assert_int_equal(s.word(SG_AX_ADDR_GOAL_POSITION), goal[i]);
    assert_int_equal(s.word(SG_AX_ADDR_TORQUE_LIMIT), limit[i]);
    assert_int_equal(s.word(SG_AX_ADDR_MOVING_SPEED), 200);
    assert_int_equal(bus.servo[i].position_units, pos[i]);
    assert_int_equal(bus.servo[i].load_raw, (uint16_t)std::lround(0.15 * (i + 1) / 1.5 * 1023));
  }
  assert_true(dev.counters().sync_writes > 5);
  assert_int_equal(dev.counters().bad_packets, 0);
}
#endif

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(ping_and_status_packet_by_hand),
      cmocka_unit_test(read_six_bytes_at_36_from_id_4_by_hand),
      cmocka_unit_test(write_goal_as_in_the_emanual),
      cmocka_unit_test(byte_by_byte_fragmentation),
      cmocka_unit_test(resync_after_garbage_and_bad_length),
      cmocka_unit_test(checksum_error_gets_bit_4_but_not_for_broadcast),
      cmocka_unit_test(instruction_and_range_errors),
      cmocka_unit_test(sync_write_sets_every_servo_and_records_its_time),
      cmocka_unit_test(broadcast_write_reg_write_and_action),
      cmocka_unit_test(factory_reset_answers_then_servo_is_id_1),
      cmocka_unit_test(status_return_levels_0_and_1),
      cmocka_unit_test(return_delay_sets_the_reply_time),
      cmocka_unit_test(duplicate_and_bad_ids_are_refused),
#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
      cmocka_unit_test(firmware_bus_driver_against_the_device),
#endif
  };
  return cmocka_run_group_tests_name("plant/dynamixel_bus_device", tests, nullptr, nullptr);
}
