/* Tests for core/include/softgrasp_fw/hand_protocol.h: the bus-load figure recomputed here from
 * first principles, the ID map (unique, 11-bit, clear of the sensors' range), and pack/unpack
 * round trips with scaling and saturation. */
#include "fw_test.h"

#include "softgrasp_fw/hand_protocol.h"

/* Worst-case stuffed frame length, counted field by field: SOF 1, ID 11, RTR 1, IDE 1, r0 1,
   DLC 4, data 8n, CRC 15 -> 34 + 8n bits exposed to stuffing, at most one stuff bit per 4 after
   the first: floor((34 + 8n - 1) / 4); then CRC delimiter 1, ACK 2, EOF 7, IFS 3 = 13. */
static unsigned bits(unsigned n) { return 34 + 8 * n + (34 + 8 * n - 1) / 4 + 13; }

static void bus_load_under_half_at_nominal_rates(void **state) {
  (void)state;
  assert_int_equal(bits(0), 55); assert_int_equal(bits(8), 135);
  for (unsigned n = 0; n <= 8; ++n) assert_int_equal(sg_can_frame_bits_worst(n), bits(n));
  /* frame table: (dlc, frames per second) at the documented nominal rates */
  const struct { unsigned dlc, hz; } t[] = {
      {0, 3 * 250}, {8, 3 * 250}, {6, 3 * 250},       /* F/T request + two responses, 3 sensors */
      {8, 100},                                       /* COMMAND */
      {8, 3 * 100}, {8, 3 * 100},                     /* SP_POINT, SP_DIR */
      {8, 3 * 1},                                     /* GAINS */
      {2, 10}, {4, 10},                               /* HOST_HB, HAND_HB */
      {8, 50},                                        /* STATUS */
      {8, 3 * 50}, {8, 3 * 50}, {6, 3 * 50},          /* TLM_JOINTS, TLM_FORCE, TLM_TORQUE */
  };
  unsigned long total = 0;
  for (size_t i = 0; i < sizeof t / sizeof t[0]; ++i) total += (unsigned long)bits(t[i].dlc) * t[i].hz;
  assert_int_equal(total, 389855ul);
  assert_int_equal(sg_bus_load_nominal_bps(), total);
  assert_true(total < SG_CAN_BITRATE_BPS / 2);
  printf("bus load at nominal rates: %lu bit/s = %.1f %% of 1 Mbit/s\n", total, 100.0 * total / 1e6);
}

static void id_map_is_unique_and_clear_of_sensors(void **state) {
  (void)state;
  uint16_t ids[64];
  unsigned n = 0;
  ids[n++] = SG_ID_COMMAND; ids[n++] = SG_ID_HOST_HB; ids[n++] = SG_ID_TLM_CFG;
  ids[n++] = SG_ID_STATUS; ids[n++] = SG_ID_HAND_HB;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    ids[n++] = (uint16_t)(SG_ID_SP_POINT + f); ids[n++] = (uint16_t)(SG_ID_SP_DIR + f);
    ids[n++] = (uint16_t)(SG_ID_GAINS + f); ids[n++] = (uint16_t)(SG_ID_TLM_JOINTS + f);
    ids[n++] = (uint16_t)(SG_ID_TLM_FORCE + f); ids[n++] = (uint16_t)(SG_ID_TLM_TORQUE + f);
  }
  for (unsigned i = 0; i < n; ++i) {
    assert_true(ids[i] <= 0x7FF);
    assert_true(ids[i] > 0x07F); /* sensors: bases 1..7 -> 0x010..0x07F */
    for (unsigned j = i + 1; j < n; ++j) assert_int_not_equal(ids[i], ids[j]);
  }
  /* host commands outrank hand telemetry */
  assert_true(SG_ID_COMMAND < SG_ID_STATUS && SG_ID_SP_DIR + 2 < SG_ID_STATUS);
}

static void setpoint_round_trip_and_scaling(void **state) {
  (void)state;
  sg_can_frame_t f;
  const sg_msg_sp_point_t p = {.p_HC_m = {0.1234f, -0.05f, 0.2f}, .target_is_force = false, .target = 0.0025f};
  sg_pack_sp_point(2, &p, &f);
  assert_int_equal(f.id, 0x112); assert_int_equal(f.dlc, 8);
  /* 0.1234 m = 1234 x 0.1 mm, little-endian */
  assert_int_equal(f.data[0], 1234 & 0xFF); assert_int_equal(f.data[1], 1234 >> 8);
  assert_int_equal(sg_get_u16(&f.data[6]), 2500);
  sg_msg_sp_point_t q;
  assert_int_equal(sg_unpack_sp_point(&f, &q), 2);
  FW_ASSERT_NEAR(q.p_HC_m[1], -0.05, 1e-7);
  assert_false(q.target_is_force);
  FW_ASSERT_NEAR(q.target, 0.0025, 1e-9);
  const sg_msg_sp_point_t pf = {.p_HC_m = {0, 0, 0}, .target_is_force = true, .target = 3.5f};
  sg_pack_sp_point(0, &pf, &f);
  assert_int_equal(sg_get_u16(&f.data[6]), 0x8000 | 3500);
  sg_unpack_sp_point(&f, &q);
  assert_true(q.target_is_force);
  FW_ASSERT_NEAR(q.target, 3.5, 1e-6);
  /* saturation: 5 m is out of range */
  const sg_msg_sp_point_t far = {.p_HC_m = {5.0f, -5.0f, NAN}, .target = 1.0f};
  sg_pack_sp_point(0, &far, &f);
  assert_int_equal(sg_get_i16(&f.data[0]), 32767);
  assert_int_equal(sg_get_i16(&f.data[2]), -32768);
  assert_int_equal(sg_get_i16(&f.data[4]), 0);
  /* dir */
  const sg_msg_sp_dir_t d = {.n_H = {0.6f, 0.0f, -0.8f}, .force_limit_N = 12.5f};
  sg_pack_sp_dir(1, &d, &f);
  assert_int_equal(f.id, 0x119);
  sg_msg_sp_dir_t e;
  assert_int_equal(sg_unpack_sp_dir(&f, &e), 1);
  FW_ASSERT_NEAR(e.n_H[0], 0.6, 4e-5);
  FW_ASSERT_NEAR(e.n_H[2], -0.8, 4e-5);
  FW_ASSERT_NEAR(e.force_limit_N, 12.5, 1e-6);
  /* wrong DLC or ID rejected */
  f.dlc = 7;
  assert_int_equal(sg_unpack_sp_dir(&f, &e), -1);
  f.dlc = 8; f.id = SG_ID_SP_DIR + 3;
  assert_int_equal(sg_unpack_sp_dir(&f, &e), -1);
}

static void command_gains_status_telemetry_round_trip(void **state) {
  (void)state;
  sg_can_frame_t f;
  const sg_msg_command_t c = {.mode = SG_MODE_GRASP, .finger_mask = 5, .seq = 9, .flags = SG_CMD_FLAG_CLEAR_FAULTS, .clear_mask = 0x1234,
                              .hold_mode = SG_HOLD_LOCK};
  sg_pack_command(&c, &f);
  /* the layout of the header comment: [4..5] little-endian, [6] hold mode, [7] 0 */
  const uint8_t wire[8] = {SG_MODE_GRASP, 5, 9, SG_CMD_FLAG_CLEAR_FAULTS, 0x34, 0x12, 1, 0};
  assert_memory_equal(f.data, wire, 8);
  sg_msg_command_t c2;
  memset(&c2, 0xAA, sizeof c2);
  assert_true(sg_unpack_command(&f, &c2));
  assert_int_equal(c2.mode, c.mode);
  assert_int_equal(c2.finger_mask, c.finger_mask);
  assert_int_equal(c2.seq, c.seq);
  assert_int_equal(c2.flags, c.flags);
  assert_int_equal(c2.clear_mask, c.clear_mask);
  assert_int_equal(c2.hold_mode, SG_HOLD_LOCK);
  /* a host that predates the field sends 0 there: the force loop */
  f.data[6] = 0;
  assert_true(sg_unpack_command(&f, &c2));
  assert_int_equal(c2.hold_mode, SG_HOLD_FORCE);
  const sg_msg_gains_t g = {200.0f, 2.5f, 100.0f, 0.75f};
  sg_pack_gains(0, &g, &f);
  sg_msg_gains_t g2;
  assert_int_equal(sg_unpack_gains(&f, &g2), 0);
  FW_ASSERT_NEAR(g2.kd_grasp_Ns_per_m, 2.5, 1e-6);
  FW_ASSERT_NEAR(g2.kd_pos_Ns_per_m, 0.75, 1e-6);
  const sg_msg_status_t s = {SG_MODE_RELEASE, SG_MODE_GRASP, SG_REASON_FAULT, 42, SG_FAULT_FORCE_LIMIT, 4, 7};
  sg_pack_status(&s, &f);
  sg_msg_status_t s2;
  assert_true(sg_unpack_status(&f, &s2));
  assert_memory_equal(&s, &s2, sizeof s);
  const sg_msg_tlm_joints_t j = {{0.5f, -1.25f, 3.0f}, SG_TLM_FLAG_CONTACT, 0.5f};
  sg_pack_tlm_joints(1, &j, &f);
  sg_msg_tlm_joints_t j2;
  assert_int_equal(sg_unpack_tlm_joints(&f, &j2), 1);
  FW_ASSERT_NEAR(j2.q_rad[1], -1.25, 1e-4);
  FW_ASSERT_NEAR(j2.contact_step, 128.0 / 255, 1e-6);
  const float fh[3] = {1.5f, -200.0f, 400.0f};
  sg_pack_tlm_force(2, fh, 3.25f, &f);
  float fh2[3], fn;
  assert_int_equal(sg_unpack_tlm_force(&f, fh2, &fn), 2);
  FW_ASSERT_NEAR(fh2[0], 1.5, 1e-5);
  FW_ASSERT_NEAR(fh2[2], 327.67, 1e-3); /* saturated */
  FW_ASSERT_NEAR(fn, 3.25, 1e-5);
  const float th[3] = {0.01f, -0.5f, 0.0001f};
  sg_pack_tlm_torque(0, th, &f);
  float th2[3];
  assert_int_equal(sg_unpack_tlm_torque(&f, th2), 0);
  FW_ASSERT_NEAR(th2[1], -0.5, 1e-6);
  assert_int_equal(f.dlc, SG_DLC_TLM_TORQUE);
}

/* HAND_HB: [0] counter, [1] mode, [2..3] faults little-endian (the layout of the header's table);
 * the unpack gives back what was packed and refuses another ID or length. */
static void hand_heartbeat_round_trip(void **state) {
  (void)state;
  sg_can_frame_t f;
  sg_pack_hand_hb(200, SG_MODE_HOLD, (uint16_t)(SG_FAULT_FT_SILENT | SG_FAULT_CONFIG), &f);
  assert_int_equal(f.id, 0x181);
  assert_int_equal(f.dlc, 4);
  assert_int_equal(f.data[0], 200);
  assert_int_equal(f.data[1], 3);
  assert_int_equal(f.data[2], 0x04);  /* bit 2 */
  assert_int_equal(f.data[3], 0x10);  /* bit 12 = bit 4 of the high byte */
  sg_msg_hand_hb_t m;
  assert_true(sg_unpack_hand_hb(&f, &m));
  assert_int_equal(m.counter, 200);
  assert_int_equal(m.mode, SG_MODE_HOLD);
  assert_int_equal(m.faults, SG_FAULT_FT_SILENT | SG_FAULT_CONFIG);
  f.dlc = 3;
  assert_false(sg_unpack_hand_hb(&f, &m));
  f.dlc = 4;
  f.id = SG_ID_STATUS;
  assert_false(sg_unpack_hand_hb(&f, &m));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bus_load_under_half_at_nominal_rates),
      cmocka_unit_test(id_map_is_unique_and_clear_of_sensors),
      cmocka_unit_test(setpoint_round_trip_and_scaling),
      cmocka_unit_test(command_gains_status_telemetry_round_trip),
      cmocka_unit_test(hand_heartbeat_round_trip),
  };
  return cmocka_run_group_tests_name("fw_hand_protocol", tests, NULL, NULL);
}
