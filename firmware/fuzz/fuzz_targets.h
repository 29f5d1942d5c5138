/* fuzz_targets.h - one fuzz target per frame/packet parser of the firmware. Each takes an
 * arbitrary byte string, drives the parser (and the state machine behind it) with it, checks
 * invariants and abort()s when one breaks. Built two ways: with libFuzzer (clang, `make fuzz`,
 * libfuzzer_main.c) and with the deterministic mutator of fuzz_smoke.c (gcc + ASan/UBSan,
 * run briefly by `make test`). */
#ifndef SOFTGRASP_FW_FUZZ_TARGETS_H
#define SOFTGRASP_FW_FUZZ_TARGETS_H
#include <stddef.h>
#include <stdint.h>

#include "softgrasp_fw/hand_protocol.h"

int sg_fuzz_ft_sensor(const uint8_t *data, size_t n); /* F/T frames (NETCANOEM protocol) */
int sg_fuzz_dynamixel(const uint8_t *data, size_t n); /* Dynamixel 1.0 status bytes + bus driver */
int sg_fuzz_slcan(const uint8_t *data, size_t n);     /* SLCAN byte stream */
int sg_fuzz_host(const uint8_t *data, size_t n);      /* host frames into the whole hand */
int sg_fuzz_control(const uint8_t *data, size_t n);   /* the hand with answering devices (fuzz_control.c) */

/* What the last sg_fuzz_control input did (for the smoke suite's check that the seeds reach the
 * control law): ticks run in each mode, ticks on which some finger's force-limit clamp acted or
 * some finger was locked (SG_HOLD_LOCK), and every fault bit raised. */
typedef struct sg_fuzz_control_stats {
  int ticks, ticks_in_mode[SG_MODE_COUNT_], ticks_limited, ticks_locked;
  uint32_t faults_seen;
} sg_fuzz_control_stats_t;
void sg_fuzz_control_last(sg_fuzz_control_stats_t *out);

/* What the firmware sends through the port (the port stubs of fuzz_targets.c) is also handed to
 * this sink while it is set: the control target's simulated devices. The port contract has no
 * context argument, hence one pointer in the harness. */
typedef struct sg_fuzz_sink {
  void (*can)(void *ctx, const sg_can_frame_t *f);
  void (*servo)(void *ctx, uint8_t finger, const uint8_t *bytes, size_t n);
  void *ctx;
} sg_fuzz_sink_t;
void sg_fuzz_set_sink(const sg_fuzz_sink_t *sink); /* NULL: none */
#endif
