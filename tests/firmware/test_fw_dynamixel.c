/* Tests for core/dynamixel: packets against the AX-12A manual's worked examples, the status
 * parser on valid, corrupted, truncated and noisy input, and the finger bus driver's start-up,
 * transaction layout, error bits and reply timeouts. */
#include "fw_test.h"

#include "fw_sim.h"
#include "softgrasp_fw/dynamixel.h"
#include "softgrasp_fw/hand_protocol.h"

static void packets_match_manual_examples(void **state) {
  (void)state;
  uint8_t b[64];
  /* ping ID 1: FF FF 01 02 01 FB */
  const uint8_t ping[] = {0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};
  assert_int_equal(sg_dxl_build(b, sizeof b, 1, SG_DXL_INST_PING, NULL, 0), 6);
  assert_memory_equal(b, ping, 6);
  /* read temperature (addr 0x2B, 1 byte) of ID 1: FF FF 01 04 02 2B 01 CC */
  const uint8_t rd[] = {0xFF, 0xFF, 0x01, 0x04, 0x02, 0x2B, 0x01, 0xCC};
  assert_int_equal(sg_dxl_build_read(b, sizeof b, 1, 0x2B, 1), 8);
  assert_memory_equal(b, rd, 8);
  /* sync write example (4 servos, goal position + speed at 0x1E, L = 4) ... checksum 0x12 */
  const uint8_t ids[4] = {0, 1, 2, 3};
  const uint8_t data[16] = {0x10, 0x00, 0x50, 0x01, 0x20, 0x02, 0x60, 0x03,
                            0x30, 0x00, 0x70, 0x01, 0x20, 0x02, 0x80, 0x03};
  const uint8_t sw[] = {0xFF, 0xFF, 0xFE, 0x18, 0x83, 0x1E, 0x04, 0x00, 0x10, 0x00, 0x50, 0x01, 0x01, 0x20,
                        0x02, 0x60, 0x03, 0x02, 0x30, 0x00, 0x70, 0x01, 0x03, 0x20, 0x02, 0x80, 0x03, 0x12};
  assert_int_equal(sg_dxl_build_sync_write(b, sizeof b, 0x1E, 4, ids, data, 4), sizeof sw);
  assert_memory_equal(b, sw, sizeof sw);
  /* no room / too many params */
  assert_int_equal(sg_dxl_build(b, 5, 1, SG_DXL_INST_PING, NULL, 0), 0);
  uint8_t big[SG_DXL_MAX_PARAMS + 1] = {0};
  assert_int_equal(sg_dxl_build(b, sizeof b, 1, SG_DXL_INST_WRITE, big, sizeof big), 0);
}

static sg_dxl_rx_t feed(sg_dxl_parser_t *p, const uint8_t *b, size_t n, sg_dxl_status_t *st, int *packets) {
  sg_dxl_rx_t last = SG_DXL_RX_NONE;
  for (size_t i = 0; i < n; ++i) {
    const sg_dxl_rx_t r = sg_dxl_parse_byte(p, b[i], st);
    if (r == SG_DXL_RX_PACKET && packets) (*packets)++;
    if (r != SG_DXL_RX_NONE) last = r;
  }
  return last;
}

static void parser_valid_corrupted_truncated_noisy(void **state) {
  (void)state;
  sg_dxl_parser_t p;
  sg_dxl_status_t st;
  sg_dxl_parser_reset(&p);
  const uint8_t temp[] = {0xFF, 0xFF, 0x01, 0x03, 0x00, 0x20, 0xDB}; /* manual: temperature 32 */
  assert_int_equal(feed(&p, temp, sizeof temp, &st, NULL), SG_DXL_RX_PACKET);
  assert_int_equal(st.id, 1); assert_int_equal(st.error, 0);
  assert_int_equal(st.n_params, 1); assert_int_equal(st.params[0], 0x20);
  /* one flipped bit anywhere after the header -> bad checksum (or bad length) */
  for (size_t i = 2; i < sizeof temp; ++i)
    for (int bit = 0; bit < 8; ++bit) {
      uint8_t c[sizeof temp];
      memcpy(c, temp, sizeof c);
      c[i] ^= (uint8_t)(1u << bit);
      sg_dxl_parser_reset(&p);
      int packets = 0;
      feed(&p, c, sizeof c, &st, &packets);
      /* flipping ID to 0xFF leaves the parser in the header: still no packet */
      if (packets) fail_msg("corrupted byte %zu bit %d accepted", i, bit);
    }
  /* garbage, a lone FF, FF FF FF, then the packet */
  sg_dxl_parser_reset(&p);
  const uint8_t noisy[] = {0x00, 0x13, 0xFF, 0x42, 0xFF, 0xFF, 0xFF, 0x01, 0x03, 0x00, 0x20, 0xDB};
  int packets = 0;
  feed(&p, noisy, sizeof noisy, &st, &packets);
  assert_int_equal(packets, 1);
  /* truncated: no packet, and the next good packet still parses after the parser is reset */
  sg_dxl_parser_reset(&p);
  assert_int_equal(feed(&p, temp, 5, &st, NULL), SG_DXL_RX_NONE);
  sg_dxl_parser_reset(&p);
  assert_int_equal(feed(&p, temp, sizeof temp, &st, NULL), SG_DXL_RX_PACKET);
  /* bad lengths */
  const uint8_t short_len[] = {0xFF, 0xFF, 0x01, 0x01};
  assert_int_equal(feed(&p, short_len, sizeof short_len, &st, NULL), SG_DXL_RX_BAD_LENGTH);
  const uint8_t long_len[] = {0xFF, 0xFF, 0x01, SG_DXL_MAX_PARAMS + 3};
  assert_int_equal(feed(&p, long_len, sizeof long_len, &st, NULL), SG_DXL_RX_BAD_LENGTH);
  /* error byte passes through */
  uint8_t err[] = {0xFF, 0xFF, 0x05, 0x02, SG_DXL_ERR_OVERLOAD, 0};
  err[5] = (uint8_t)~(0x05 + 0x02 + SG_DXL_ERR_OVERLOAD);
  assert_int_equal(feed(&p, err, sizeof err, &st, NULL), SG_DXL_RX_PACKET);
  assert_int_equal(st.error, SG_DXL_ERR_OVERLOAD);
}

/* ---- bus driver ------------------------------------------------------------------------ */
static const sg_dxl_bus_cfg_t kBus = {.ids = {4, 5, 6}, .reply_timeout_ms = 1, .fault_count = 3};

typedef struct fixture {
  sg_dxl_bus_t bus;
  sim_bus_t sim;
  uint32_t now;
  uint8_t last_tx[SG_DXL_TX_MAX];
  size_t last_n;
} fixture_t;

static void step(fixture_t *fx, bool command, const uint16_t *goal, const uint16_t *limit) {
  static const uint16_t z[3] = {0, 0, 0};
  fx->last_n = sg_dxl_bus_tick(&fx->bus, &kBus, fx->now, command, goal ? goal : z, limit ? limit : z,
                               fx->last_tx, sizeof fx->last_tx);
  if (fx->last_n) {
    uint8_t reply[256];
    const size_t r = sim_bus_feed(&fx->sim, fx->last_tx, fx->last_n, reply);
    sg_dxl_bus_rx(&fx->bus, &kBus, reply, r);
  }
  fx->now++;
}

static void start(fixture_t *fx) {
  memset(fx, 0, sizeof *fx);
  sg_dxl_bus_init(&fx->bus);
  sim_bus_init(&fx->sim, 4);
  fx->now = 500;
}

static void startup_then_sync_write_and_round_robin_reads(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  for (int i = 0; i < 6; ++i) step(&fx, true, NULL, NULL);
  assert_true(fx.bus.running);
  assert_int_equal(fx.sim.writes, 6);
  for (int s = 0; s < 3; ++s) {
    assert_int_equal(fx.sim.s[s].ram[SG_AX_ADDR_RETURN_DELAY], 0);
    assert_int_equal(fx.sim.s[s].ram[SG_AX_ADDR_TORQUE_ENABLE], 1);
  }
  for (int i = 0; i < 3; ++i) step(&fx, true, NULL, NULL); /* reads fill positions */
  assert_true(sg_dxl_bus_positions_valid(&fx.bus));
  assert_int_equal(fx.bus.servo[1].position_units, 512);
  const uint16_t goal[3] = {600, 700, 800}, limit[3] = {100, 200, 300};
  step(&fx, true, goal, limit);
  /* sync write: 6 + 2 + 3 x (1 + 6) = 29 bytes, then a read of 8 */
  assert_int_equal(fx.last_n, 29 + 8);
  assert_int_equal(fx.last_tx[2], 0xFE); assert_int_equal(fx.last_tx[4], 0x83);
  assert_int_equal(fx.last_tx[5], SG_AX_ADDR_GOAL_POSITION); assert_int_equal(fx.last_tx[6], 6);
  assert_int_equal(fx.last_tx[29 + 4], SG_DXL_INST_READ);
  /* each servo's block: id, goal L H, moving speed L H (0: no speed control), limit L H */
  assert_int_equal(fx.last_tx[7], 4);
  assert_int_equal(fx.last_tx[8] | (fx.last_tx[9] << 8), 600);
  assert_int_equal(fx.last_tx[10] | (fx.last_tx[11] << 8), 0);
  assert_int_equal(fx.last_tx[12] | (fx.last_tx[13] << 8), 100);
  assert_int_equal(fx.last_tx[29 + 5], SG_AX_ADDR_PRESENT_POSITION);
  for (int s = 0; s < 3; ++s) {
    assert_int_equal(fx.sim.s[s].ram[30] | (fx.sim.s[s].ram[31] << 8), goal[s]);
    assert_int_equal(fx.sim.s[s].ram[34] | (fx.sim.s[s].ram[35] << 8), limit[s]);
  }
  for (int i = 0; i < 3; ++i) step(&fx, true, goal, limit);
  assert_int_equal(fx.bus.servo[2].position_units, 800);
  assert_int_equal(fx.bus.faults, 0);
  assert_int_equal(fx.bus.n_timeouts, 0);
}

static void timeouts_raise_fault_after_count(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  for (int i = 0; i < 9; ++i) step(&fx, true, NULL, NULL);
  fx.sim.s[1].silent = true;
  /* servo 1 is read every third transaction; each timeout costs one extra tick */
  int ticks = 0;
  while (!(fx.bus.faults & SG_FAULT_SERVO_TIMEOUT) && ticks < 100) { step(&fx, true, NULL, NULL); ticks++; }
  assert_true(fx.bus.faults & SG_FAULT_SERVO_TIMEOUT);
  assert_int_equal(fx.bus.servo[1].timeouts_in_row, kBus.fault_count);
  assert_true(ticks <= 3 * (3 + 1) + 1);
  /* a reply in time resets the count */
  fx.sim.s[1].silent = false;
  fx.bus.faults = 0;
  for (int i = 0; i < 6; ++i) step(&fx, true, NULL, NULL);
  assert_int_equal(fx.bus.servo[1].timeouts_in_row, 0);
  assert_int_equal(fx.bus.faults, 0);
}

static void bus_waits_for_reply_until_deadline(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  uint8_t tx[SG_DXL_TX_MAX];
  const uint16_t z[3] = {0};
  assert_true(sg_dxl_bus_tick(&fx.bus, &kBus, 10, true, z, z, tx, sizeof tx) > 0);
  /* same ms: the reply is still due, nothing is sent on the half-duplex line */
  assert_int_equal(sg_dxl_bus_tick(&fx.bus, &kBus, 10, true, z, z, tx, sizeof tx), 0);
  /* next ms: timeout counted, packet re-sent */
  assert_true(sg_dxl_bus_tick(&fx.bus, &kBus, 11, true, z, z, tx, sizeof tx) > 0);
  assert_int_equal(fx.bus.n_timeouts, 1);
}

static void error_bits_and_corrupted_replies(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  for (int i = 0; i < 9; ++i) step(&fx, true, NULL, NULL);
  fx.sim.s[0].error = SG_DXL_ERR_OVERHEAT;
  for (int i = 0; i < 3; ++i) step(&fx, true, NULL, NULL);
  assert_true(fx.bus.faults & SG_FAULT_SERVO_ERROR);
  fx.sim.s[0].error = SG_DXL_ERR_ANGLE; /* angle limit: counted, not a fault */
  fx.bus.faults = 0;
  for (int i = 0; i < 3; ++i) step(&fx, true, NULL, NULL);
  assert_int_equal(fx.bus.faults, 0);
  fx.sim.s[0].error = 0;
  /* corrupted replies: checksum flipped, fault after fault_count in a row */
  for (int k = 0; k < (int)kBus.fault_count; ++k) {
    uint8_t tx[SG_DXL_TX_MAX];
    const uint16_t z[3] = {512, 512, 512};
    size_t n;
    do { n = sg_dxl_bus_tick(&fx.bus, &kBus, fx.now++, true, z, z, tx, sizeof tx); } while (!n);
    uint8_t reply[64];
    const size_t r = sim_bus_feed(&fx.sim, tx, n, reply);
    assert_true(r > 0);
    reply[r - 1] ^= 0x01;
    sg_dxl_bus_rx(&fx.bus, &kBus, reply, r);
  }
  assert_true(fx.bus.faults & SG_FAULT_SERVO_COMM);
  assert_int_equal(fx.bus.n_bad_checksum, kBus.fault_count);
  /* a reply from the wrong servo is not taken as the awaited one */
  fixture_t f2;
  start(&f2);
  uint8_t tx[SG_DXL_TX_MAX];
  const uint16_t z[3] = {0};
  sg_dxl_bus_tick(&f2.bus, &kBus, 1, true, z, z, tx, sizeof tx);
  uint8_t wrong[8];
  const size_t w = sim_status(wrong, 9, 0, NULL, 0);
  sg_dxl_bus_rx(&f2.bus, &kBus, wrong, w);
  assert_int_equal(f2.bus.n_unexpected, 1);
  assert_int_equal(f2.bus.await, SG_DXL_AWAIT_WRITE);
}

/* The plant (or a UART) answers a read after its timeout: the late reply arrives while the
 * next servo's reply is awaited. It is a timing symptom already counted as a timeout, not a
 * corrupted line: fault_count of them in a row must not raise SERVO_COMM. */
static void late_replies_of_our_servos_are_not_comm_errors(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  for (int i = 0; i < 9; ++i) step(&fx, true, NULL, NULL);
  assert_int_equal(fx.bus.faults, 0);
  const uint16_t z[3] = {512, 512, 512};
  for (int k = 0; k < 2 * (int)kBus.fault_count; ++k) {
    uint8_t tx[SG_DXL_TX_MAX], reply[64];
    size_t n;
    do { n = sg_dxl_bus_tick(&fx.bus, &kBus, fx.now++, true, z, z, tx, sizeof tx); } while (!n);
    const size_t r = sim_bus_feed(&fx.sim, tx, n, reply); /* answer kept back */
    assert_true(r > 0);
    fx.now += kBus.reply_timeout_ms;                       /* the read times out ... */
    do { n = sg_dxl_bus_tick(&fx.bus, &kBus, fx.now++, true, z, z, tx, sizeof tx); } while (!n);
    sg_dxl_bus_rx(&fx.bus, &kBus, reply, r);               /* ... and its reply comes during the next */
    uint8_t r2[64];
    sg_dxl_bus_rx(&fx.bus, &kBus, r2, sim_bus_feed(&fx.sim, tx, n, r2)); /* which is answered in time */
  }
  assert_int_equal(fx.bus.n_late, 2 * kBus.fault_count);
  assert_int_equal(fx.bus.n_unexpected, 0);
  assert_false(fx.bus.faults & SG_FAULT_SERVO_COMM);
  assert_false(fx.bus.faults & SG_FAULT_SERVO_TIMEOUT); /* each servo answered in time in between */
  assert_int_equal(fx.bus.n_timeouts, 2 * kBus.fault_count);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(packets_match_manual_examples),
      cmocka_unit_test(parser_valid_corrupted_truncated_noisy),
      cmocka_unit_test(startup_then_sync_write_and_round_robin_reads),
      cmocka_unit_test(timeouts_raise_fault_after_count),
      cmocka_unit_test(late_replies_of_our_servos_are_not_comm_errors),
      cmocka_unit_test(bus_waits_for_reply_until_deadline),
      cmocka_unit_test(error_bits_and_corrupted_replies),
  };
  return cmocka_run_group_tests_name("fw_dynamixel", tests, NULL, NULL);
}
