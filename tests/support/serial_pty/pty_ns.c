/* sg-pty-ns: run a command where libserialport accepts pseudo-terminals (README.md here).
 *
 *   sg-pty-ns [--usb NAME=PTY,VID:PID,MANUFACTURER,PRODUCT,SERIAL]... [--] COMMAND [ARGS...]
 *
 * In a private mount namespace (unshare(CLONE_NEWNS), everything made private first, so nothing
 * is seen or changed outside it and it all vanishes with the command):
 *  1. /sys/class/tty becomes a tmpfs copy of itself (the same relative symlinks) plus
 *     pts/0..pts/1023 and every /dev/pts/N that exists now, as symlinks whose target names
 *     neither "usb" nor "bluetooth": libserialport then takes /dev/pts/N as a native port;
 *  2. each --usb NAME=... adds /dev/NAME -> PTY and a fake USB device under /sys/class/tty
 *     (busnum, devnum, idVendor, idProduct, manufacturer, product, serial), so sp_list_ports()
 *     lists /dev/NAME as a USB adapter with those ids. /dev is then a tmpfs holding bind mounts of
 *     the real /dev entries (device nodes, /dev/pts, /dev/shm, ...) and the aliases;
 *  3. LD_PRELOAD gets libsg_pty_shim.so (next to this program): the modem-line ioctls a pty
 *     lacks and the 8E1/8O1 framing a pty cannot keep (modem_shim.c); SG_PTY_TERMIOS_DIR names
 *     the shim's scratch directory (in the tmpfs above), SG_PTY_NS=1 tells a program it is
 *     inside; ASAN_OPTIONS gets verify_asan_link_order=0 (a preload precedes libasan).
 * Then it execs COMMAND. Needs root (CAP_SYS_ADMIN) for unshare and mount. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#define TTY "/sys/class/tty"
#define MAX_ENTRIES 4096
#define MAX_ALIASES 8

struct alias {
  char name[64], pty[PATH_MAX], manufacturer[128], product[128], serial[128];
  unsigned vid, pid;
};

static void die(const char* what) {
  fprintf(stderr, "sg-pty-ns: %s: %s\n", what, strerror(errno));
  exit(125);
}

static void write_text(const char* dir, const char* file, const char* text) {
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/%s", dir, file);
  FILE* f = fopen(path, "w");
  if (!f) die(path);
  fprintf(f, "%s\n", text);
  fclose(f);
}

static void mkdir_p(const char* path) {
  char tmp[PATH_MAX];
  snprintf(tmp, sizeof tmp, "%s", path);
  for (char* p = tmp + 1; *p; ++p)
    if (*p == '/') {
      *p = 0;
      if (mkdir(tmp, 0755) != 0 && errno != EEXIST) die(tmp);
      *p = '/';
    }
  if (mkdir(tmp, 0755) != 0 && errno != EEXIST) die(tmp);
}

static int parse_alias(const char* spec, struct alias* a) {
  /* NAME=PTY,VID:PID,MANUFACTURER,PRODUCT,SERIAL */
  memset(a, 0, sizeof *a);
  const char* eq = strchr(spec, '=');
  if (!eq || eq == spec || (size_t)(eq - spec) >= sizeof a->name) return -1;
  memcpy(a->name, spec, (size_t)(eq - spec));
  if (strchr(a->name, '/')) return -1;
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", eq + 1);
  char* fields[5] = {0};
  int n = 0;
  char* save = NULL;
  for (char* tok = strtok_r(buf, ",", &save); tok && n < 5; tok = strtok_r(NULL, ",", &save)) fields[n++] = tok;
  if (n != 5) return -1;
  if (sscanf(fields[1], "%x:%x", &a->vid, &a->pid) != 2) return -1;
  snprintf(a->pty, sizeof a->pty, "%s", fields[0]);
  snprintf(a->manufacturer, sizeof a->manufacturer, "%s", fields[2]);
  snprintf(a->product, sizeof a->product, "%s", fields[3]);
  snprintf(a->serial, sizeof a->serial, "%s", fields[4]);
  return 0;
}

/* Replaces /dev by a tmpfs of bind mounts of the real entries (staged under stage). */
static void rebuild_dev(const char* stage, const struct alias* aliases, int n_alias) {
  if (mkdir(stage, 0755) != 0) die(stage);
  if (mount("/dev", stage, NULL, MS_BIND | MS_REC, NULL) != 0) die("bind /dev");
  if (mount("tmpfs", "/dev", "tmpfs", 0, "mode=0755") != 0) die("tmpfs on /dev");
  DIR* d = opendir(stage);
  if (!d) die(stage);
  struct dirent* e;
  while ((e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    char src[PATH_MAX], dst[PATH_MAX];
    snprintf(src, sizeof src, "%s/%s", stage, e->d_name);
    snprintf(dst, sizeof dst, "/dev/%s", e->d_name);
    struct stat st;
    if (lstat(src, &st) != 0) continue;
    if (S_ISLNK(st.st_mode)) {
      char target[PATH_MAX];
      const ssize_t k = readlink(src, target, sizeof target - 1);
      if (k <= 0) continue;
      target[k] = 0;
      if (symlink(target, dst) != 0) die(dst);
      continue;
    }
    if (S_ISDIR(st.st_mode)) {
      if (mkdir(dst, st.st_mode & 07777) != 0) die(dst);
    } else {
      const int fd = open(dst, O_CREAT | O_WRONLY | O_CLOEXEC, 0600);
      if (fd < 0) die(dst);
      close(fd);
    }
    if (mount(src, dst, NULL, MS_BIND | MS_REC, NULL) != 0) die(dst);
  }
  closedir(d);
  if (umount2(stage, MNT_DETACH) != 0) die("umount stage");
  if (rmdir(stage) != 0) die(stage);
  for (int i = 0; i < n_alias; ++i) {
    char dst[PATH_MAX];
    snprintf(dst, sizeof dst, "/dev/%s", aliases[i].name);
    if (symlink(aliases[i].pty, dst) != 0) die(dst);
  }
}

int main(int argc, char** argv) {
  struct alias aliases[MAX_ALIASES];
  int n_alias = 0, argi = 1;
  while (argi < argc) {
    if (!strcmp(argv[argi], "--")) {
      ++argi;
      break;
    }
    if (!strcmp(argv[argi], "--usb") && argi + 1 < argc) {
      if (n_alias == MAX_ALIASES || parse_alias(argv[argi + 1], &aliases[n_alias]) != 0) {
        fprintf(stderr, "sg-pty-ns: bad --usb '%s' (NAME=PTY,VID:PID,MANUFACTURER,PRODUCT,SERIAL)\n", argv[argi + 1]);
        return 125;
      }
      ++n_alias;
      argi += 2;
      continue;
    }
    break;
  }
  if (argi >= argc) {
    fprintf(stderr, "usage: sg-pty-ns [--usb NAME=PTY,VID:PID,MANUFACTURER,PRODUCT,SERIAL]... [--] COMMAND [ARGS...]\n");
    return 125;
  }

  /* What /sys/class/tty holds now (names and link targets), before the tmpfs hides it. */
  static char names[MAX_ENTRIES][64], targets[MAX_ENTRIES][256];
  int n = 0;
  DIR* d = opendir(TTY);
  if (!d) die(TTY);
  struct dirent* e;
  while ((e = readdir(d)) && n < MAX_ENTRIES) {
    char path[PATH_MAX];
    snprintf(path, sizeof path, TTY "/%s", e->d_name);
    const ssize_t k = readlink(path, targets[n], sizeof targets[n] - 1);
    if (k <= 0 || strlen(e->d_name) >= sizeof names[n]) continue;
    targets[n][k] = 0;
    snprintf(names[n], sizeof names[n], "%s", e->d_name);
    ++n;
  }
  closedir(d);

  if (unshare(CLONE_NEWNS) != 0) die("unshare(CLONE_NEWNS) (needs root)");
  if (mount(NULL, "/", NULL, MS_REC | MS_PRIVATE, NULL) != 0) die("make / private");
  if (mount("tmpfs", TTY, "tmpfs", 0, "mode=0755") != 0) die("tmpfs on " TTY);
  for (int i = 0; i < n; ++i) {
    char path[PATH_MAX];
    snprintf(path, sizeof path, TTY "/%s", names[i]);
    if (symlink(targets[i], path) != 0) die(path);
  }
  mkdir_p(TTY "/pts");
  for (int i = 0; i < 1024; ++i) {
    char path[PATH_MAX], target[64];
    snprintf(path, sizeof path, TTY "/pts/%d", i);
    snprintf(target, sizeof target, "../../../devices/softgrasp-pty/pts%d", i);
    if (symlink(target, path) != 0) die(path);
  }
  if ((d = opendir("/dev/pts"))) { /* numbers above 1023 that exist now */
    while ((e = readdir(d))) {
      char* end = NULL;
      const long num = strtol(e->d_name, &end, 10);
      if (!end || *end || end == e->d_name || num < 1024) continue;
      char path[PATH_MAX], target[64];
      snprintf(path, sizeof path, TTY "/pts/%ld", num);
      snprintf(target, sizeof target, "../../../devices/softgrasp-pty/pts%ld", num);
      if (symlink(target, path) != 0 && errno != EEXIST) die(path);
    }
    closedir(d);
  }
  for (int i = 0; i < n_alias; ++i) {
    /* <dev>/<iface>/<name>/device -> ".." so that "<tty>/NAME/device/../busnum" is <dev>/busnum */
    char dev[PATH_MAX], iface[PATH_MAX + 16], tty[2 * PATH_MAX], link[PATH_MAX], text[32];
    snprintf(dev, sizeof dev, TTY "/.softgrasp-usb/usb%d/%d-1", i + 1, i + 1);
    snprintf(iface, sizeof iface, "%s/%d-1:1.0", dev, i + 1);
    snprintf(tty, sizeof tty, "%s/%s", iface, aliases[i].name);
    mkdir_p(tty);
    snprintf(link, sizeof link, "%s/device", tty);
    if (symlink("..", link) != 0) die(link);
    snprintf(text, sizeof text, "%d", i + 1);
    write_text(dev, "busnum", text);
    write_text(dev, "devnum", "2");
    snprintf(text, sizeof text, "%04x", aliases[i].vid);
    write_text(dev, "idVendor", text);
    snprintf(text, sizeof text, "%04x", aliases[i].pid);
    write_text(dev, "idProduct", text);
    write_text(dev, "manufacturer", aliases[i].manufacturer);
    write_text(dev, "product", aliases[i].product);
    write_text(dev, "serial", aliases[i].serial);
    char target[PATH_MAX];
    snprintf(target, sizeof target, ".softgrasp-usb/usb%d/%d-1/%d-1:1.0/%s", i + 1, i + 1, i + 1, aliases[i].name);
    snprintf(link, sizeof link, TTY "/%s", aliases[i].name);
    if (symlink(target, link) != 0) die(link);
  }
  mkdir_p(TTY "/.softgrasp-termios");
  setenv("SG_PTY_TERMIOS_DIR", TTY "/.softgrasp-termios", 1);
  setenv("SG_PTY_NS", "1", 1);
  if (n_alias > 0) rebuild_dev(TTY "/.softgrasp-olddev", aliases, n_alias);

  /* The shim, found next to this executable. */
  char self[PATH_MAX];
  const ssize_t k = readlink("/proc/self/exe", self, sizeof self - 1);
  if (k <= 0) die("/proc/self/exe");
  self[k] = 0;
  char* slash = strrchr(self, '/');
  if (slash) *slash = 0;
  char shim[PATH_MAX + 32], preload[2 * PATH_MAX + 64], asan[1024];
  snprintf(shim, sizeof shim, "%s/libsg_pty_shim.so", self);
  if (access(shim, R_OK) != 0) die(shim);
  const char* old = getenv("LD_PRELOAD");
  snprintf(preload, sizeof preload, "%s%s%s", shim, old && *old ? ":" : "", old && *old ? old : "");
  setenv("LD_PRELOAD", preload, 1);
  const char* old_asan = getenv("ASAN_OPTIONS");
  snprintf(asan, sizeof asan, "%s%sverify_asan_link_order=0", old_asan ? old_asan : "", old_asan && *old_asan ? ":" : "");
  setenv("ASAN_OPTIONS", asan, 1);
  execvp(argv[argi], argv + argi);
  fprintf(stderr, "sg-pty-ns: cannot run %s: %s\n", argv[argi], strerror(errno));
  return 127;
}
