/* Tests for core/ft_sensor: start-up reads (calibration rows, counts, units), decoding against
 * numbers computed here, tare, out-of-order / malformed / unexpected frames, status bits
 * (reset on CAN error 14, fault bits, sensor watchdog), the silent-sensor bound, bad configs. */
#include "fw_test.h"

#include "fw_sim.h"
#include "softgrasp_fw/ft_sensor.h"

static const sg_ft_cfg_t kCfg = {.base_id = 2, .response_timeout_ms = 5, .silent_ms = 20,
                                 .reset_wait_ms = 20, .tare_samples = 4};

typedef struct fixture {
  sg_ft_t ft;
  sim_ft_t sim;
  uint32_t now;
  int requests[16]; /* per opcode */
} fixture_t;

/* One ms: poll, answer every request through the simulated sensor. */
static void step(fixture_t *fx) {
  sg_can_frame_t rq, rsp[3];
  if (sg_ft_poll(&fx->ft, &kCfg, fx->now, &rq)) {
    assert_int_equal(rq.id >> 4, kCfg.base_id);
    fx->requests[rq.id & 0xF]++;
    const int n = sim_ft_answer(&fx->sim, &rq, rsp);
    for (int i = 0; i < n; ++i) assert_true(sg_ft_on_frame(&fx->ft, &kCfg, &rsp[i], fx->now));
  }
  fx->now++;
}

static void start(fixture_t *fx) {
  memset(fx, 0, sizeof *fx);
  fx->now = 1000;
  sim_ft_default(&fx->sim, kCfg.base_id);
  sg_ft_init(&fx->ft, fx->now);
}

static void run_until_ready(fixture_t *fx) {
  for (int i = 0; i < 100 && !sg_ft_ready(&fx->ft); ++i) step(fx);
  assert_true(sg_ft_ready(&fx->ft));
}

static void startup_reads_calibration_counts_units_then_tares(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  fx.sim.sg[2] = 100; /* a constant load during the tare */
  run_until_ready(&fx);
  assert_int_equal(fx.requests[0x2], 12); /* six rows, then the same six as a check */
  assert_int_equal(fx.requests[0x7], 1);
  assert_int_equal(fx.requests[0x8], 1);
  assert_int_equal(fx.requests[0x0], kCfg.tare_samples);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) FW_ASSERT_NEAR(fx.ft.M[r][c], fx.sim.M[r][c], 0);
  assert_int_equal(fx.ft.counts_per_force, 1000000u);
  assert_int_equal(fx.ft.counts_per_torque, 250000u);
  /* bias: row 1 sees 50 * 100 counts -> 5000 / 1e6 N; row 2 sees 1000 * 100 -> 0.1 N */
  FW_ASSERT_NEAR(fx.ft.bias[1], 0.005, 1e-7);
  FW_ASSERT_NEAR(fx.ft.bias[2], 0.1, 1e-6);
  assert_int_equal(fx.ft.faults, 0);
}

static void decodes_wrench_with_matrix_and_counts(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  run_until_ready(&fx);
  const int16_t sg[6] = {1000, -2000, 300, 4000, -500, 600};
  memcpy(fx.sim.sg, sg, sizeof sg);
  step(&fx);
  /* w_r = (1000 sg_r + 50 sg_{r+1 mod 6}) / cpu, cpu = 1e6 for forces, 2.5e5 for torques */
  for (int r = 0; r < 6; ++r) {
    const double counts = 1000.0 * sg[r] + 50.0 * sg[(r + 1) % 6];
    FW_ASSERT_NEAR(fx.ft.wrench_S[r], counts / (r < 3 ? 1e6 : 2.5e5), 1e-6);
  }
  assert_true(fx.ft.fresh);
}

static void pure_calibration_function(void **state) {
  (void)state;
  float M[6][6] = {{0}};
  M[0][5] = 2.0f; M[5][0] = -1.0f; M[3][3] = 4.0f;
  const int16_t sg[6] = {10, 0, 0, 7, 0, 3};
  float w[6];
  sg_ft_apply_calibration(M, 2, 4, sg, w);
  FW_ASSERT_NEAR(w[0], 2.0 * 3 / 2, 1e-7);
  FW_ASSERT_NEAR(w[3], 4.0 * 7 / 4, 1e-7);
  FW_ASSERT_NEAR(w[5], -10.0 / 4, 1e-7);
  FW_ASSERT_NEAR(w[1], 0, 0);
}

static void data_frames_in_either_order(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  run_until_ready(&fx);
  fx.sim.sg[0] = 2000; fx.sim.sg[1] = 1000;
  sg_can_frame_t rq, rsp[3];
  assert_true(sg_ft_poll(&fx.ft, &kCfg, fx.now, &rq));
  assert_int_equal(sim_ft_answer(&fx.sim, &rq, rsp), 2);
  const uint32_t before = fx.ft.n_samples;
  sg_ft_on_frame(&fx.ft, &kCfg, &rsp[1], fx.now); /* B first */
  assert_int_equal(fx.ft.n_samples, before);
  sg_ft_on_frame(&fx.ft, &kCfg, &rsp[0], fx.now);
  assert_int_equal(fx.ft.n_samples, before + 1);
  FW_ASSERT_NEAR(fx.ft.wrench_S[0], (1000.0 * 2000 + 50.0 * 1000) / 1e6, 1e-6);
}

static void malformed_and_unexpected_frames_change_nothing(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  run_until_ready(&fx);
  const float w0 = fx.ft.wrench_S[0];
  /* data frame with no request outstanding */
  sg_can_frame_t a = {.id = (uint16_t)(kCfg.base_id << 4), .dlc = 8, .data = {0, 0, 0x7F, 0xFF}};
  sg_ft_on_frame(&fx.ft, &kCfg, &a, fx.now);
  assert_int_equal(fx.ft.n_unexpected, 1);
  sg_can_frame_t rq;
  sg_ft_poll(&fx.ft, &kCfg, fx.now, &rq);
  /* wrong DLCs */
  a.dlc = 7;
  sg_ft_on_frame(&fx.ft, &kCfg, &a, fx.now);
  sg_can_frame_t b = {.id = (uint16_t)((kCfg.base_id << 4) | 1), .dlc = 8};
  sg_ft_on_frame(&fx.ft, &kCfg, &b, fx.now);
  assert_int_equal(fx.ft.n_malformed, 2);
  /* our own request seen on the bus is ignored */
  sg_ft_on_frame(&fx.ft, &kCfg, &rq, fx.now);
  assert_int_equal(fx.ft.n_malformed, 2);
  FW_ASSERT_NEAR(fx.ft.wrench_S[0], w0, 0);
  /* another sensor's frame is not ours */
  sg_can_frame_t other = {.id = (uint16_t)((kCfg.base_id + 1) << 4), .dlc = 8};
  assert_false(sg_ft_on_frame(&fx.ft, &kCfg, &other, fx.now));
  /* only half a sample, then the next request: one missed */
  sg_can_frame_t rsp[3];
  sim_ft_answer(&fx.sim, &rq, rsp);
  sg_ft_on_frame(&fx.ft, &kCfg, &rsp[0], fx.now);
  sg_ft_poll(&fx.ft, &kCfg, fx.now + 4, &rq);
  assert_int_equal(fx.ft.n_missed, 1);
  /* a stray B of the old request alone does not complete the new one */
  const uint32_t ns = fx.ft.n_samples;
  sg_ft_on_frame(&fx.ft, &kCfg, &rsp[1], fx.now + 4);
  assert_int_equal(fx.ft.n_samples, ns);
}

static void can_error_bit_resets_and_rereads_keeping_tare(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  fx.sim.sg[0] = 100;
  run_until_ready(&fx);
  const float bias0 = fx.ft.bias[0];
  fx.sim.status = SG_FT_STATUS_CAN_ERROR | SG_FT_STATUS_ANY_ERROR;
  step(&fx);                           /* sample with bit 14 */
  assert_true(fx.ft.faults & SG_FAULT_FT_CAN_RESET);
  assert_int_equal(fx.ft.phase, SG_FT_RESET);
  step(&fx);                           /* reset request */
  assert_int_equal(fx.requests[0xC], 1);
  assert_int_equal(fx.sim.resets, 1);
  for (int i = 0; i < 19; ++i) step(&fx);
  assert_int_equal(fx.requests[0x2], 12); /* still waiting */
  for (int i = 0; i < 30 && !sg_ft_ready(&fx.ft); ++i) step(&fx);
  assert_true(sg_ft_ready(&fx.ft));
  assert_int_equal(fx.requests[0x2], 24);
  FW_ASSERT_NEAR(fx.ft.bias[0], bias0, 0); /* re-read, not re-tared */
}

static void fault_status_bits_discard_sample(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  run_until_ready(&fx);
  const uint32_t ns = fx.ft.n_samples;
  fx.sim.status = (1u << 3) | SG_FT_STATUS_ANY_ERROR; /* supply fault */
  fx.sim.sg[0] = 30000;
  step(&fx);
  assert_true(fx.ft.faults & SG_FAULT_FT_ERROR);
  assert_int_equal(fx.ft.n_samples, ns);
  assert_true(fx.ft.wrench_S[0] < 1.0f);
  fx.ft.faults = 0;
  fx.sim.status = SG_FT_STATUS_ANY_ERROR; /* "any error" with no specific bit: still an error */
  step(&fx);
  assert_true(fx.ft.faults & SG_FAULT_FT_ERROR);
  assert_int_equal(fx.ft.n_samples, ns);
  fx.sim.status = SG_FT_STATUS_WATCHDOG; /* sensor rebooted: calibration re-read */
  step(&fx);
  assert_int_equal(fx.ft.phase, SG_FT_CAL_ROWS);
}

static void silent_sensor_detected_within_bound(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  run_until_ready(&fx);
  const uint32_t last = fx.now - 1;
  fx.sim.silent = true;
  while (fx.now <= last + kCfg.silent_ms) {
    assert_false(sg_ft_is_silent(&fx.ft, &kCfg, fx.now));
    step(&fx);
  }
  assert_true(sg_ft_is_silent(&fx.ft, &kCfg, last + kCfg.silent_ms + 1));
  /* also at start-up: never answered */
  fixture_t f2;
  start(&f2);
  f2.sim.silent = true;
  for (int i = 0; i <= kCfg.silent_ms; ++i) step(&f2);
  assert_true(sg_ft_is_silent(&f2.ft, &kCfg, f2.now));
  /* re-sent with a doubling timeout: at 0, 5 and 5 + 10 = 15 ms (the next would be at 35 ms) */
  assert_int_equal(f2.requests[0x2], 3);
  assert_int_equal(f2.ft.n_retries, 2);
}

static void bad_configuration_fails_safe(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  fx.sim.unit_f = 1; /* lbf */
  for (int i = 0; i < 50; ++i) step(&fx);
  assert_int_equal(fx.ft.phase, SG_FT_FAILED);
  assert_true(fx.ft.faults & SG_FAULT_CONFIG);
  start(&fx);
  fx.sim.cpt = 0;
  for (int i = 0; i < 50; ++i) step(&fx);
  assert_int_equal(fx.ft.phase, SG_FT_FAILED);
  start(&fx);
  fx.sim.M[3][1] = NAN;
  for (int i = 0; i < 50; ++i) step(&fx);
  assert_int_equal(fx.ft.phase, SG_FT_FAILED);
  assert_true(fx.ft.faults & SG_FAULT_CONFIG);
}

/* Polls once; returns true (and the request) when one was sent. */
static bool poll_once(fixture_t *fx, sg_can_frame_t *rq) {
  const bool sent = sg_ft_poll(&fx->ft, &kCfg, fx->now, rq);
  if (sent) fx->requests[rq->id & 0xF]++;
  return sent;
}

static void feed(fixture_t *fx, const sg_can_frame_t *rsp, int n) {
  for (int i = 0; i < n; ++i) sg_ft_on_frame(&fx->ft, &kCfg, &rsp[i], fx->now);
}

/* Row 0's first request answered late, after its re-send: the answer to the re-send follows.
 * Row answers carry no row index; without the hold-off the second answer would be stored as
 * row 1 (every later row shifted by one). The hold-off drops it. */
static void late_answer_to_a_resent_row_is_not_taken_for_the_next(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  sg_can_frame_t rq, first[3], second[3];
  assert_true(poll_once(&fx, &rq));
  assert_int_equal(sim_ft_answer(&fx.sim, &rq, first), 3);
  fx.now += kCfg.response_timeout_ms;  /* no answer within the timeout */
  assert_true(poll_once(&fx, &rq));     /* re-sent */
  assert_int_equal(rq.data[0], 0);
  assert_int_equal(sim_ft_answer(&fx.sim, &rq, second), 3);
  fx.now += 1;
  feed(&fx, first, 3);                  /* the late answer completes row 0 */
  assert_int_equal(fx.ft.axis, 1);
  assert_false(poll_once(&fx, &rq));    /* waits out the re-sent request's timeout (2 x 5 ms) */
  feed(&fx, second, 3);                 /* dropped: no request outstanding */
  assert_int_equal(fx.ft.n_unexpected, 3);
  assert_int_equal(fx.ft.axis, 1);
  fx.now += 2 * kCfg.response_timeout_ms;
  run_until_ready(&fx);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) FW_ASSERT_NEAR(fx.ft.M[r][c], fx.sim.M[r][c], 0);
  assert_int_equal(fx.ft.n_cal_mismatch, 0);
  assert_int_equal(fx.ft.n_retries, 1);
}

/* An answer later than any timeout still lands as the wrong row; the check pass sees it and
 * the matrix is read again. */
static void check_pass_catches_a_shifted_row(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  sg_can_frame_t rq, rsp[3], stale[3];
  assert_true(poll_once(&fx, &rq));
  sim_ft_answer(&fx.sim, &rq, stale); /* row 0's answer, kept back */
  sim_ft_answer(&fx.sim, &rq, rsp);
  feed(&fx, rsp, 3);                   /* row 0 read */
  fx.now += 1;
  assert_true(poll_once(&fx, &rq));
  assert_int_equal(rq.data[0], 1);
  feed(&fx, stale, 3);                 /* a duplicate of row 0 arrives while row 1 is asked for */
  assert_int_equal(fx.ft.axis, 2);
  FW_ASSERT_NEAR(fx.ft.M[1][0], fx.sim.M[0][0], 0); /* taken for row 1 */
  fx.now += 1;
  run_until_ready(&fx);
  assert_int_equal(fx.ft.n_cal_mismatch, 1);
  assert_int_equal(fx.requests[0x2], 2 + 4 + 2 + 12); /* rows 0-1, rows 2-5, the check up to the bad row 1, two full passes */
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) FW_ASSERT_NEAR(fx.ft.M[r][c], fx.sim.M[r][c], 0);
  assert_int_equal(fx.ft.faults, 0);
}

/* A sensor whose rows never read the same twice is a bad configuration, not a loop forever. */
static void rows_that_never_agree_fail_the_sensor(void **state) {
  (void)state;
  fixture_t fx;
  start(&fx);
  for (int i = 0; i < 2000 && fx.ft.phase != SG_FT_FAILED; ++i) {
    fx.sim.M[2][2] = 1000.0f + (float)i; /* changes between any two reads */
    step(&fx);
  }
  assert_int_equal(fx.ft.phase, SG_FT_FAILED);
  assert_true(fx.ft.faults & SG_FAULT_CONFIG);
  assert_int_equal(fx.ft.n_cal_mismatch, SG_FT_MAX_CAL_MISMATCH);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(startup_reads_calibration_counts_units_then_tares),
      cmocka_unit_test(decodes_wrench_with_matrix_and_counts),
      cmocka_unit_test(pure_calibration_function),
      cmocka_unit_test(data_frames_in_either_order),
      cmocka_unit_test(malformed_and_unexpected_frames_change_nothing),
      cmocka_unit_test(can_error_bit_resets_and_rereads_keeping_tare),
      cmocka_unit_test(fault_status_bits_discard_sample),
      cmocka_unit_test(silent_sensor_detected_within_bound),
      cmocka_unit_test(bad_configuration_fails_safe),
      cmocka_unit_test(late_answer_to_a_resent_row_is_not_taken_for_the_next),
      cmocka_unit_test(check_pass_catches_a_shifted_row),
      cmocka_unit_test(rows_that_never_agree_fail_the_sensor),
  };
  return cmocka_run_group_tests_name("fw_ft_sensor", tests, NULL, NULL);
}
