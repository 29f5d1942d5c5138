/* main_posix.c - the hand firmware as a Linux process.
 *   softgrasp_fw_posix [--can SELF_SOCK PEER_SOCK] [--ptys] [--ticks N] [--help] [--version]
 * CAN: SLCAN datagrams on Unix sockets (can_transport.h). --ptys opens one pseudo-terminal per
 * finger's servo bus and prints "servo<f> <path>" lines. The loop runs the 1 kHz tick on
 * CLOCK_MONOTONIC absolute deadlines, draining the descriptors before each tick; --ticks N
 * stops after N ticks (0 = forever). Exit status 0 (also for --help and --version), or 2 on bad
 * arguments (named) and set-up errors.
 */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "port.h"
#include "port_bounds.h"
#include "port_posix.h"
#include "softgrasp_fw/hand.h"
#include "softgrasp/common/version.h" /* --version: the host build's generated version_info.c */

static uint32_t ms_since(const struct timespec *t0) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (uint32_t)((t.tv_sec - t0->tv_sec) * 1000 + (t.tv_nsec - t0->tv_nsec) / 1000000);
}

static void usage(FILE *to) {
  fprintf(to,
          "softgrasp_fw_posix: the hand firmware as a Linux process (the POSIX port of firmware/core)\n"
          "Usage: softgrasp_fw_posix [OPTIONS]\n\n"
          "Options:\n"
          "  -h,--help                   print this help and exit\n"
          "  --version                   print the program's version and git commit, and exit\n"
          "  --can SELF_SOCK PEER_SOCK   the CAN bus: SLCAN datagrams on these Unix sockets (default: no CAN)\n"
          "  --ptys                      open one pseudo-terminal per finger's servo bus; prints \"servo<f> <path>\"\n"
          "  --ticks N                   stop after N 1 kHz ticks (default 0: run until killed)\n\n"
          "Exit codes: 0 done, 2 bad arguments or a set-up error.\n");
}

/* One argument error: its message naming the argument, exit 2 (the grammar of every softgrasp program). */
static int bad_argument(const char *what, const char *arg) {
  fprintf(stderr, "softgrasp_fw_posix: %s '%s' (see --help)\n", what, arg);
  return 2;
}

int main(int argc, char **argv) {
  const char *self = NULL, *peer = NULL;
  bool ptys = false;
  unsigned long ticks = 0;
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) { usage(stdout); return 0; }
    else if (!strcmp(argv[i], "--version")) {
      printf("softgrasp_fw_posix %s (commit %s)\n", softgrasp_version, softgrasp_commit);
      return 0;
    }
    else if (!strcmp(argv[i], "--can")) {
      if (i + 2 >= argc) return bad_argument("--can needs two socket paths, SELF_SOCK PEER_SOCK, after", argv[i]);
      self = argv[++i];
      peer = argv[++i];
    }
    else if (!strcmp(argv[i], "--ptys")) ptys = true;
    else if (!strcmp(argv[i], "--ticks")) {
      if (i + 1 >= argc) return bad_argument("--ticks needs a count after", argv[i]);
      char *end = NULL;
      errno = 0;
      ticks = strtoul(argv[++i], &end, 10);
      if (errno != 0 || end == argv[i] || *end != '\0' || argv[i][0] == '-')
        return bad_argument("--ticks: not a tick count (a whole number >= 0):", argv[i]);
    }
    else return bad_argument("unknown argument", argv[i]);
  }
  sg_posix_port_t *port = sg_posix_port();
  if (self) {
    const int rc = sg_can_transport_open(&port->can, self, peer);
    if (rc < 0) { fprintf(stderr, "softgrasp_fw_posix: cannot bind %s: %s\n", self, strerror(-rc)); return 2; }
    port->can_open = true;
  }
  if (ptys)
    for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
      char name[64];
      const int rc = sg_posix_open_servo_pty(f, name, sizeof name);
      if (rc < 0) { fprintf(stderr, "softgrasp_fw_posix: pty: %s\n", strerror(-rc)); return 2; }
      printf("servo%u %s\n", f, name);
    }
  printf("softgrasp_fw_posix ready\n");
  fflush(stdout);

  static sg_hand_config_t cfg;
  static sg_hand_t hand;
  sg_hand_default_config(&cfg);
  /* A desktop kernel on a virtual machine is no RTOS: a SCHED_FIFO process sleeping 1 ms ticks
   * on these machines, idle otherwise, was woken 54 ms late once in 40 s (the hypervisor
   * stops a vCPU). The core's bounds are the real hand's (hand_config.c); this port widens the
   * ones such a stall of the firmware or of the plant trips, so a stall is not taken for a
   * fault: a tick is an overrun beyond 100 ms (2 ms on the MCU), a sensor
   * is silent after 100 ms (20 ms), a servo times out after 3 ms (1 ms: the AX-12A at 1 Mbps
   * answers in ~0.1 ms, the plant through a pty) and faults after 20 timeouts in a row (5, i.e.
   * ~180 ms here). The setpoint-stale bounds (100 ms, 1 s) stay: the HIL asserts them. */
  cfg.overrun_ms = SG_POSIX_OVERRUN_MS;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    cfg.finger[f].ft.silent_ms = SG_POSIX_FT_SILENT_MS;
    cfg.finger[f].bus.reply_timeout_ms = SG_POSIX_SERVO_REPLY_TIMEOUT_MS;
    cfg.finger[f].bus.fault_count = SG_POSIX_SERVO_FAULT_COUNT;
  }
  struct timespec t0, next;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  next = t0;
  sg_hand_init(&hand, &cfg, 0, port_boot_flags());
  for (unsigned long k = 0; ticks == 0 || k < ticks; ++k) {
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) { next.tv_nsec -= 1000000000; next.tv_sec++; }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR) {}
    const uint32_t now = ms_since(&t0);
    sg_can_frame_t f;
    if (port->can_open)
      for (int n = 0, rc; n < 64 && (rc = sg_can_transport_recv(&port->can, &f)) != 0; ++n)
        if (rc == 1) sg_hand_can_rx(&hand, &f, now);
    for (uint8_t fi = 0; fi < SG_NUM_FINGERS; ++fi) {
      if (port->servo_fd[fi] < 0) continue;
      uint8_t buf[256];
      const ssize_t n = read(port->servo_fd[fi], buf, sizeof buf);
      if (n > 0) sg_hand_servo_rx(&hand, fi, buf, (size_t)n);
    }
    sg_hand_tick(&hand, now);
  }
  sg_can_transport_close(&port->can);
  return 0;
}
