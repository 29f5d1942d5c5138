/* fuzz_smoke.c - runs every fuzz target (fuzz_targets.h) for a bounded number of inputs inside
 * `make test`: random byte strings and mutations (flip, insert, delete, splice) of the
 * structured seeds of fuzz_seeds.h (a sensor start-up, servo replies, SLCAN lines, a host grasp
 * sequence, grasps against answering devices through the control law). Deterministic (fixed PRNG seed), built with ASan + UBSan; a crash or an invariant
 * abort() fails the suite. SG_FUZZ_SMOKE_ITERS overrides the per-target count (default 20000).
 * `make fuzz` runs the same targets under libFuzzer for longer. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "fuzz_seeds.h"
#include "fuzz_targets.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void) {
  rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
  return (uint32_t)(rng >> 16);
}

#define MAX_IN SG_FUZZ_SEED_MAX
typedef int (*target_t)(const uint8_t *, size_t);

static size_t mutate(uint8_t *b, size_t n, const uint8_t *seed, size_t seed_n) {
  if (seed_n && (rnd() & 3)) { n = seed_n; memcpy(b, seed, n); }
  const unsigned edits = 1 + rnd() % 8;
  for (unsigned e = 0; e < edits; ++e) {
    const unsigned op = rnd() % 4;
    if (op == 0 && n) b[rnd() % n] ^= (uint8_t)(1u << (rnd() % 8));
    else if (op == 1 && n < MAX_IN) { const size_t at = rnd() % (n + 1); memmove(b + at + 1, b + at, n - at); b[at] = (uint8_t)rnd(); n++; }
    else if (op == 2 && n) { const size_t at = rnd() % n; memmove(b + at, b + at + 1, n - at - 1); n--; }
    else if (n) b[rnd() % n] = (uint8_t)rnd();
  }
  return n;
}

/* iters / divisor inputs: random byte strings and mutations of the seed */
static void run(target_t t, const uint8_t *seed, size_t seed_n, long divisor) {
  const char *env = getenv("SG_FUZZ_SMOKE_ITERS");
  const long iters = (env ? atol(env) : 20000) / divisor;
  static uint8_t buf[MAX_IN];
  size_t n = 0;
  t(NULL, 0);
  t(seed, seed_n);
  for (long i = 0; i < iters; ++i) {
    if (i % 4 == 0) { n = rnd() % 256; for (size_t k = 0; k < n; ++k) buf[k] = (uint8_t)rnd(); }
    else n = mutate(buf, n, seed, seed_n);
    t(buf, n);
  }
}

static void ft_sensor(void **state) {
  (void)state;
  uint8_t seed[SG_FUZZ_SEED_MAX];
  run(sg_fuzz_ft_sensor, seed, sg_seed_ft_sensor(seed, sizeof seed), 1);
}

static void dynamixel(void **state) {
  (void)state;
  uint8_t seed[SG_FUZZ_SEED_MAX];
  run(sg_fuzz_dynamixel, seed, sg_seed_dynamixel(seed, sizeof seed), 1);
}

static void slcan(void **state) {
  (void)state;
  uint8_t seed[SG_FUZZ_SEED_MAX];
  run(sg_fuzz_slcan, seed, sg_seed_slcan(seed, sizeof seed), 1);
}

static void host(void **state) {
  (void)state;
  uint8_t seed[SG_FUZZ_SEED_MAX];
  run(sg_fuzz_host, seed, sg_seed_host(seed, sizeof seed), 1);
}

/* Each input runs up to 600 ticks of the whole hand with its devices: a tenth of the count,
 * spread over the seeds' variants. */
static void control(void **state) {
  (void)state;
  for (int v = 0; v < SG_SEED_CONTROL_VARIANTS; ++v) {
    uint8_t seed[SG_FUZZ_SEED_MAX];
    run(sg_fuzz_control, seed, sg_seed_control(seed, sizeof seed, v), 10 * SG_SEED_CONTROL_VARIANTS);
  }
}

/* The seeds take the control target where the issue says the fuzzer never went: each runs the
 * control law (pd_control.c) in the modes and through the events its comment names. */
static void control_seeds_reach_the_control_law(void **state) {
  (void)state;
  uint8_t seed[SG_FUZZ_SEED_MAX];
  sg_fuzz_control_stats_t st[SG_SEED_CONTROL_VARIANTS];
  for (int v = 0; v < SG_SEED_CONTROL_VARIANTS; ++v) {
    sg_fuzz_control(seed, sg_seed_control(seed, sizeof seed, v));
    sg_fuzz_control_last(&st[v]);
  }
  /* 0: from IDLE through APPROACH, GRASP and HOLD; 7 N on a 5 N limit: FORCE_LIMIT, RELEASE */
  assert_true(st[0].ticks_in_mode[SG_MODE_APPROACH] > 0 && st[0].ticks_in_mode[SG_MODE_GRASP] > 0);
  assert_true(st[0].ticks_in_mode[SG_MODE_HOLD] > 0 && st[0].ticks_in_mode[SG_MODE_RELEASE] > 0);
  assert_true(st[0].faults_seen & SG_FAULT_FORCE_LIMIT);
  /* 1: 4.7 N above r F_lim = 4.5 N: the clamp acts in GRASP; then finger 1 over the limit */
  assert_true(st[1].ticks_in_mode[SG_MODE_GRASP] > 0 && st[1].ticks_limited > 0);
  assert_true(st[1].faults_seen & SG_FAULT_FORCE_LIMIT);
  /* 2: HOLD locked, then the overload bit of a servo */
  assert_true(st[2].ticks_locked > 0);
  assert_true(st[2].faults_seen & SG_FAULT_SERVO_ERROR);
  /* 3: HOLD on the force loop until finger 1's sensor is silent */
  assert_true(st[3].ticks_in_mode[SG_MODE_HOLD] > 0);
  assert_true(st[3].faults_seen & SG_FAULT_FT_SILENT);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(ft_sensor),
      cmocka_unit_test(dynamixel),
      cmocka_unit_test(slcan),
      cmocka_unit_test(host),
      cmocka_unit_test(control),
      cmocka_unit_test(control_seeds_reach_the_control_law),
  };
  return cmocka_run_group_tests_name("fw_fuzz_smoke", tests, NULL, NULL);
}
