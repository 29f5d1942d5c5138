/* LD_PRELOAD shim for libserialport on pseudo-terminals (tests/support/serial_pty/README.md).
 * 1. libserialport reads and sets the modem lines (TIOCMGET/TIOCMSET/TIOCMBIS/TIOCMBIC) on open
 *    and when DTR/RTS change; a pty implements none of them (EINVAL/ENOTTY) and sp_open would
 *    fail. When - and only when - the real ioctl fails that way, this shim answers from a
 *    per-process copy of the modem bits.
 * 2. The Linux pty driver forces CS8 and clears PARENB on every termios change (pty_set_termios),
 *    and libserialport reads the settings back and fails ("cannot set parity") when 8E1 does not
 *    stick. For a pty slave (major 136-143) the shim remembers the framing bits last requested
 *    (CSIZE, PARENB, PARODD, CMSPAR) per device and reports them from tcgetattr/TCGETS/TCGETS2,
 *    in every process using the shim: a test opening the same pty sees what the code under test
 *    asked for. The bytes themselves cross the pty without parity, as always.
 * So the production serial code runs unchanged on a pty.
 * With SG_PTY_MODEM_LOG=FILE every change is appended to FILE as "DTR=d RTS=r\n", so a test can
 * check a BOOT0/reset sequence that no pty can carry. Test support only: never shipped. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

typedef int (*ioctl_fn)(int, unsigned long, ...);

/* The emulated modem lines. A test process owns one serial port at a time, so one set of bits per
 * process is enough; this is test support, not a driver. */
static int g_modem_bits = TIOCM_DTR | TIOCM_RTS | TIOCM_CTS | TIOCM_DSR | TIOCM_CD;

static void log_bits(void) {
  const char* path = getenv("SG_PTY_MODEM_LOG");
  if (!path || !*path) return;
  const int fd = open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  char line[32];
  const int n = snprintf(line, sizeof line, "DTR=%d RTS=%d\n", (g_modem_bits & TIOCM_DTR) ? 1 : 0,
                         (g_modem_bits & TIOCM_RTS) ? 1 : 0);
  if (n > 0) {
    ssize_t w = write(fd, line, (size_t)n);
    (void)w;
  }
  close(fd);
}

/* Framing bits per pty slave device: in this process's table, and - so that another process in
 * the same sg-pty-ns namespace (a test checking what the code under test set) sees them too -
 * one small file per device in SG_PTY_TERMIOS_DIR (a tmpfs directory sg-pty-ns makes inside its
 * private mount namespace; unset = no files). */
#define FRAMING_BITS (CSIZE | PARENB | PARODD | CMSPAR)
#define MAX_PTYS 32
static struct {
  dev_t rdev;
  tcflag_t bits;
  int used;
} g_framing[MAX_PTYS];

static int pty_rdev(int fd, dev_t* rdev) {
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return 0;
  if (major(st.st_rdev) < 136 || major(st.st_rdev) > 143) return 0; /* UNIX98 pty slaves */
  *rdev = st.st_rdev;
  return 1;
}

static void framing_path(dev_t rdev, char* path, size_t n) {
  const char* dir = getenv("SG_PTY_TERMIOS_DIR");
  if (!dir || !*dir) {
    path[0] = 0;
    return;
  }
  snprintf(path, n, "%s/%u-%u", dir, major(rdev), minor(rdev));
}

static void remember_framing(int fd, tcflag_t cflag) {
  dev_t rdev;
  if (!pty_rdev(fd, &rdev)) return;
  int slot = -1;
  for (int i = 0; i < MAX_PTYS; ++i)
    if (g_framing[i].used && g_framing[i].rdev == rdev) slot = i;
  for (int i = 0; i < MAX_PTYS && slot < 0; ++i)
    if (!g_framing[i].used) slot = i;
  if (slot < 0) return;
  g_framing[slot].used = 1;
  g_framing[slot].rdev = rdev;
  g_framing[slot].bits = cflag & FRAMING_BITS;
  char path[256];
  framing_path(rdev, path, sizeof path);
  if (!path[0]) return;
  const int f = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (f >= 0) {
    char text[32];
    const int k = snprintf(text, sizeof text, "%u\n", (unsigned)(cflag & FRAMING_BITS));
    ssize_t w = write(f, text, (size_t)k);
    (void)w;
    close(f);
  }
}

static void report_framing(int fd, tcflag_t* cflag) {
  dev_t rdev;
  if (!pty_rdev(fd, &rdev)) return;
  for (int i = 0; i < MAX_PTYS; ++i)
    if (g_framing[i].used && g_framing[i].rdev == rdev) {
      *cflag = (*cflag & ~(tcflag_t)FRAMING_BITS) | g_framing[i].bits;
      return;
    }
  char path[256], text[32] = {0};
  framing_path(rdev, path, sizeof path);
  if (!path[0]) return;
  const int f = open(path, O_RDONLY | O_CLOEXEC);
  if (f < 0) return;
  const ssize_t k = read(f, text, sizeof text - 1);
  close(f);
  if (k <= 0) return;
  *cflag = (*cflag & ~(tcflag_t)FRAMING_BITS) | ((tcflag_t)strtoul(text, NULL, 10) & FRAMING_BITS);
}

int tcsetattr(int fd, int action, const struct termios* t) {
  static int (*real)(int, int, const struct termios*);
  if (!real) real = (int (*)(int, int, const struct termios*))dlsym(RTLD_NEXT, "tcsetattr");
  dev_t rdev;
  if (!t || !pty_rdev(fd, &rdev)) return real(fd, action, t);
  /* glibc's tcsetattr reads the settings back and fails with EINVAL when CSIZE/PARENB did not
   * stick, which on a pty they never do: ask for what the pty keeps, remember what was asked. */
  struct termios kept = *t;
  kept.c_cflag = (kept.c_cflag & ~(tcflag_t)(CSIZE | PARENB | CMSPAR)) | CS8;
  const int r = real(fd, action, &kept);
  if (r == 0) remember_framing(fd, t->c_cflag);
  return r;
}

int tcgetattr(int fd, struct termios* t) {
  static int (*real)(int, struct termios*);
  if (!real) real = (int (*)(int, struct termios*))dlsym(RTLD_NEXT, "tcgetattr");
  const int r = real(fd, t);
  if (r == 0 && t) report_framing(fd, &t->c_cflag);
  return r;
}

/* struct termios2 (asm/termbits.h) starts like struct termios: c_iflag, c_oflag, c_cflag. */
struct sg_termios2_head {
  tcflag_t c_iflag, c_oflag, c_cflag, c_lflag;
};
/* _IOR/_IOW('T', 0x2A..0x2D, struct termios2) with sizeof(struct termios2) = 44 (x86, arm):
 * spelled out, since <asm/termbits.h> clashes with <termios.h>. */
#define SG_TCGETS2 0x802C542Aul
#define SG_TCSETS2 0x402C542Bul
#define SG_TCSETSW2 0x402C542Cul
#define SG_TCSETSF2 0x402C542Dul

int ioctl(int fd, unsigned long request, ...) {
  static ioctl_fn real_ioctl;
  if (!real_ioctl) real_ioctl = (ioctl_fn)dlsym(RTLD_NEXT, "ioctl");
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  const int saved_errno = errno;
  const int r = real_ioctl(fd, request, arg);
  if (r == 0 && arg) {
    struct sg_termios2_head* h = (struct sg_termios2_head*)arg;
    if (request == TCGETS || request == SG_TCGETS2) report_framing(fd, &h->c_cflag);
    if (request == TCSETS || request == TCSETSW || request == TCSETSF || request == SG_TCSETS2 || request == SG_TCSETSW2 ||
        request == SG_TCSETSF2)
      remember_framing(fd, h->c_cflag);
    return r;
  }
  if (r != -1 || (errno != EINVAL && errno != ENOTTY)) return r;
  int* bits = (int*)arg;
  switch (request) {
    case TIOCMGET:
      if (!bits) return r;
      *bits = g_modem_bits;
      break;
    case TIOCMSET:
      if (!bits) return r;
      g_modem_bits = *bits;
      log_bits();
      break;
    case TIOCMBIS:
      if (!bits) return r;
      g_modem_bits |= *bits;
      log_bits();
      break;
    case TIOCMBIC:
      if (!bits) return r;
      g_modem_bits &= ~*bits;
      log_bits();
      break;
    default:
      return r;
  }
  errno = saved_errno;
  return 0;
}
