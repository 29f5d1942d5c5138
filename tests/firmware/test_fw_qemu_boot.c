/* QEMU boot test: the ARM build of the firmware (build/firmware/softgrasp-qemu.elf) boots in
 * qemu-system-arm -M netduinoplus2; this test plays the rest of the hand over Unix-socket
 * chardevs (docs/qemu.md): the CAN bus as SLCAN lines on serial0 (the three F/T
 * sensors, simulated by fw_sim.h, and the host), the three servo buses on serial1..3 (AX-12A
 * servos, simulated). It checks, from the firmware's frames only: the boot STATUS, sensor and
 * servo start-up to ready, host-requested APPROACH and GRASP with telemetry, and the stale-host
 * failsafe HOLD -> RELEASE -> IDLE. QEMU is started and always killed by this test (teardown,
 * plus PR_SET_PDEATHSIG should the test itself die); every wait has a deadline.
 * Timing in the emulator is approximate: bounds are generous, protocol order is asserted.
 */
#include "fw_test.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fw_sim.h"
#include "softgrasp_fw/hand_protocol.h"
#include "softgrasp_fw/slcan.h"

#define ELF SOFTGRASP_BUILD_DIR "/firmware/softgrasp-qemu.elf"
#define N_SERIAL 4

typedef struct qemu {
  pid_t pid;
  char dir[64];
  int fd[N_SERIAL];
  sg_slcan_parser_t slcan;
  sim_ft_t ft[3];
  sim_bus_t bus[3];
  sg_can_frame_t rx[4096]; /* frames the firmware sent (not sensor requests) */
  int n_rx;
  int n_sensor_requests;
} qemu_t;

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int setup(void **state) {
  qemu_t *q = calloc(1, sizeof *q);
  assert_non_null(q);
  q->pid = -1;
  for (int i = 0; i < N_SERIAL; ++i) q->fd[i] = -1;
  *state = q;
  return 0;
}

static int teardown(void **state) {
  qemu_t *q = *state;
  for (int i = 0; i < N_SERIAL; ++i) if (q->fd[i] >= 0) close(q->fd[i]);
  if (q->pid > 0) {
    kill(q->pid, SIGKILL);
    waitpid(q->pid, NULL, 0);
  }
  if (q->dir[0]) {
    char p[128];
    for (int i = 0; i < N_SERIAL; ++i) { snprintf(p, sizeof p, "%s/u%d.sock", q->dir, i); unlink(p); }
    rmdir(q->dir);
  }
  free(q);
  return 0;
}

static bool have_qemu(void) { return system("command -v qemu-system-arm > /dev/null 2>&1") == 0; }

static void launch(qemu_t *q) {
  snprintf(q->dir, sizeof q->dir, "/tmp/sg_qemu_XXXXXX");
  assert_non_null(mkdtemp(q->dir));
  char chr[N_SERIAL][160], ser[N_SERIAL][32];
  char *argv[32];
  int a = 0;
  argv[a++] = "qemu-system-arm"; argv[a++] = "-M"; argv[a++] = "netduinoplus2";
  argv[a++] = "-display"; argv[a++] = "none"; argv[a++] = "-monitor"; argv[a++] = "none";
  argv[a++] = "-kernel"; argv[a++] = ELF;
  for (int i = 0; i < N_SERIAL; ++i) {
    snprintf(chr[i], sizeof chr[i], "socket,id=u%d,path=%s/u%d.sock,server=on,wait=on", i, q->dir, i);
    snprintf(ser[i], sizeof ser[i], "chardev:u%d", i);
    argv[a++] = "-chardev"; argv[a++] = chr[i]; argv[a++] = "-serial"; argv[a++] = ser[i];
  }
  argv[a] = NULL;
  q->pid = fork();
  assert_true(q->pid >= 0);
  if (q->pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) { dup2(devnull, 1); dup2(devnull, 2); }
    execvp(argv[0], argv);
    _exit(127);
  }
  /* QEMU waits for a client on each socket, in order */
  for (int i = 0; i < N_SERIAL; ++i) {
    struct sockaddr_un ad = {.sun_family = AF_UNIX};
    snprintf(ad.sun_path, sizeof ad.sun_path, "%s/u%d.sock", q->dir, i);
    const double deadline = now_s() + 10.0;
    for (;;) {
      q->fd[i] = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      if (connect(q->fd[i], (struct sockaddr *)&ad, sizeof ad) == 0) break;
      close(q->fd[i]);
      q->fd[i] = -1;
      int status;
      if (waitpid(q->pid, &status, WNOHANG) == q->pid) { q->pid = -1; fail_msg("qemu exited before serial%d connected", i); }
      if (now_s() > deadline) fail_msg("qemu: no socket %s after 10 s", ad.sun_path);
      usleep(10000);
    }
    fcntl(q->fd[i], F_SETFL, O_NONBLOCK);
  }
  for (int f = 0; f < 3; ++f) {
    sim_ft_default(&q->ft[f], (uint8_t)(1 + f));
    sim_bus_init(&q->bus[f], (uint8_t)(1 + 3 * f));
  }
  sg_slcan_parser_reset(&q->slcan);
}

static void send_all(int fd, const void *b, size_t n) {
  const uint8_t *p = b;
  const double deadline = now_s() + 2.0;
  while (n) {
    const ssize_t w = write(fd, p, n);
    if (w > 0) { p += w; n -= (size_t)w; continue; }
    if (w < 0 && errno != EAGAIN) fail_msg("write: %s", strerror(errno));
    if (now_s() > deadline) fail_msg("write to qemu blocked for 2 s");
    usleep(200);
  }
}

static void send_frame(qemu_t *q, const sg_can_frame_t *f) {
  char line[SG_SLCAN_MAX_LINE];
  const size_t n = sg_slcan_encode(f, line, sizeof line);
  send_all(q->fd[0], line, n);
}

/* Moves bytes for up to `ms`: answers sensor requests and servo packets, records the rest. */
static void pump(qemu_t *q, int ms) {
  const double end = now_s() + ms / 1000.0;
  while (now_s() < end) {
    struct pollfd p[N_SERIAL];
    for (int i = 0; i < N_SERIAL; ++i) p[i] = (struct pollfd){.fd = q->fd[i], .events = POLLIN};
    if (poll(p, N_SERIAL, 5) <= 0) continue;
    for (int i = 0; i < N_SERIAL; ++i) {
      if (!(p[i].revents & (POLLIN | POLLHUP))) continue;
      uint8_t buf[1024];
      const ssize_t n = read(q->fd[i], buf, sizeof buf);
      if (n == 0) fail_msg("qemu closed serial%d", i);
      if (n < 0) continue;
      if (i == 0) {
        for (ssize_t k = 0; k < n; ++k) {
          sg_can_frame_t f;
          if (sg_slcan_feed(&q->slcan, buf[k], &f) != SG_SLCAN_FRAME) continue;
          if (f.id < 0x080) { /* a sensor request */
            q->n_sensor_requests++;
            for (int s = 0; s < 3; ++s) {
              sg_can_frame_t out[3];
              const int m = sim_ft_answer(&q->ft[s], &f, out);
              for (int j = 0; j < m; ++j) send_frame(q, &out[j]);
            }
          } else if (q->n_rx < (int)(sizeof q->rx / sizeof q->rx[0])) {
            q->rx[q->n_rx++] = f;
          }
        }
      } else {
        uint8_t reply[512];
        const size_t r = sim_bus_feed(&q->bus[i - 1], buf, (size_t)n, reply);
        if (r) send_all(q->fd[i], reply, r);
      }
    }
  }
}

static void host_setpoints(qemu_t *q, uint8_t mode) {
  sg_can_frame_t f;
  for (uint8_t k = 0; k < 3; ++k) {
    const float phi = 2.0943951f * k;
    const sg_msg_sp_point_t p = {.p_HC_m = {0.02f * cosf(phi), 0.02f * sinf(phi), 0.14f}, .target = 0.002f};
    const sg_msg_sp_dir_t d = {.n_H = {-cosf(phi), -sinf(phi), 0}, .force_limit_N = 5.0f};
    sg_pack_sp_point(k, &p, &f); send_frame(q, &f);
    sg_pack_sp_dir(k, &d, &f); send_frame(q, &f);
  }
  const sg_msg_command_t c = {.mode = mode, .finger_mask = 7, .flags = SG_CMD_FLAG_CLEAR_FAULTS, .clear_mask = 0};
  sg_pack_command(&c, &f); send_frame(q, &f);
  sg_pack_host_hb(0, &f); send_frame(q, &f);
}

/* Waits (pumping, host frames every 20 ms when `host_mode` >= 0) until a STATUS satisfies pred. */
static bool wait_status(qemu_t *q, int timeout_ms, int host_mode, bool (*pred)(const sg_msg_status_t *, int), int arg,
                        sg_msg_status_t *out) {
  int seen = q->n_rx;
  const double end = now_s() + timeout_ms / 1000.0;
  while (now_s() < end) {
    if (host_mode >= 0) host_setpoints(q, (uint8_t)host_mode);
    pump(q, 20);
    for (; seen < q->n_rx; ++seen) {
      sg_msg_status_t s;
      if (sg_unpack_status(&q->rx[seen], &s) && pred(&s, arg)) { if (out) *out = s; return true; }
    }
  }
  return false;
}
static bool is_boot(const sg_msg_status_t *s, int a) { (void)a; return s->reason == SG_REASON_BOOT; }
static bool is_ready(const sg_msg_status_t *s, int a) { (void)a; return s->ready == 7; }
static bool is_mode(const sg_msg_status_t *s, int m) { return s->mode == m && s->reason != SG_REASON_PERIODIC; }

static void boots_and_runs_a_grasp_cycle(void **state) {
  qemu_t *q = *state;
  if (!have_qemu()) { printf("qemu-system-arm not installed: skipped\n"); skip(); }
  struct stat st;
  if (stat(ELF, &st) != 0) fail_msg("%s missing: run `make firmware` first", ELF);
  launch(q);
  sg_msg_status_t s = {0};
  assert_true(wait_status(q, 5000, -1, is_boot, 0, &s));
  assert_int_equal(s.mode, SG_MODE_IDLE);
  assert_int_equal(s.faults, 0);
  /* start-up: calibration, counts, units, tare; servo return delay + torque enable */
  if (!wait_status(q, 8000, -1, is_ready, 0, &s)) fail_msg("not ready after 8 s (sensor requests %d)", q->n_sensor_requests);
  for (int f = 0; f < 3; ++f)
    for (int j = 0; j < 3; ++j) {
      assert_int_equal(q->bus[f].s[j].ram[5], 0);  /* return delay written */
      assert_int_equal(q->bus[f].s[j].ram[24], 1); /* torque enabled */
    }
  assert_true(wait_status(q, 3000, SG_MODE_APPROACH, is_mode, SG_MODE_APPROACH, &s));
  assert_int_equal(s.prev_mode, SG_MODE_IDLE);
  assert_int_equal(s.reason, SG_REASON_HOST_REQUEST);
  assert_true(wait_status(q, 3000, SG_MODE_GRASP, is_mode, SG_MODE_GRASP, &s));
  const int from = q->n_rx;
  const int sync0 = q->bus[0].sync_writes;
  for (int i = 0; i < 25; ++i) { host_setpoints(q, SG_MODE_GRASP); pump(q, 20); }
  int tlm = 0;
  for (int i = from; i < q->n_rx; ++i) tlm += q->rx[i].id >= SG_ID_TLM_JOINTS && q->rx[i].id < SG_ID_TLM_TORQUE + 3;
  assert_true(tlm >= 9);                       /* telemetry flows (10 Hz x 9 frames nominal) */
  assert_true(q->bus[0].sync_writes > sync0);  /* and the servos are commanded */
  /* the host falls silent: HOLD, then RELEASE, then IDLE, each reported */
  const uint8_t c0 = s.counter;
  assert_true(wait_status(q, 3000, -1, is_mode, SG_MODE_HOLD, &s));
  assert_int_equal(s.reason, SG_REASON_SETPOINT_STALE);
  assert_true(wait_status(q, 4000, -1, is_mode, SG_MODE_RELEASE, &s));
  assert_int_equal(s.reason, SG_REASON_STALE_RELEASE);
  assert_true(wait_status(q, 4000, -1, is_mode, SG_MODE_IDLE, &s));
  assert_int_equal(s.reason, SG_REASON_RELEASE_DONE);
  assert_int_equal((uint8_t)(s.counter - c0), 3);
  assert_true(s.faults & SG_FAULT_SETPOINT_STALE);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(boots_and_runs_a_grasp_cycle, setup, teardown),
  };
  return cmocka_run_group_tests_name("fw_qemu_boot", tests, NULL, NULL);
}
