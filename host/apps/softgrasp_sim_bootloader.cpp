// softgrasp-sim-bootloader: the simulated STM32 ROM bootloader (sim_bootloader.hpp) on a
// pseudo-terminal. Prints the slave's path (e.g. /dev/pts/7) as the first line on stdout, then
// serves until SIGTERM/SIGINT, or until the first Go with --exit-after-go. A test drives
// softgrasp-flash against that path (tests/support/serial_pty makes libserialport accept it).
//   softgrasp-sim-bootloader [--pid 0x413] [--erase-scale S] [--fill BYTE] [--dump FILE]
//       [--exit-after-go] [--nack-command N] [--nack-write N] [--drop-in-write N] [--reset-in-write N]
//       [--nack-erase N] [--corrupt-in-read N] [--hangup-in-erase N]
// --hangup-in-erase N plays a USB adapter unplugged while the n-th erase runs: the pty is closed
// (the host's port hangs up) and the simulator exits.
// --dump FILE writes the whole flash (raw, from the flash base) after every Go and at exit,
// through a temporary file and a rename. After a Go without --exit-after-go the device returns
// to its bootloader (as a reset with BOOT0 held high would), waiting for autobaud.
#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "softgrasp/flash/sim_bootloader.hpp"
#include "tool_main.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

bool dump_flash(const std::string& path, const std::vector<uint8_t>& flash) {
  if (path.empty()) return true;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(flash.data()), static_cast<std::streamsize>(flash.size()));
    if (!out) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

bool write_all(int fd, const uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd pf{fd, POLLOUT, 0};
        ::poll(&pf, 1, 100);
        continue;
      }
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace softgrasp::flash;
  CLI::App app{"Simulated STM32 ROM bootloader (AN3155) on a pseudo-terminal"};
  softgrasp::tool::prepare_app(app, "softgrasp-sim-bootloader");
  std::string pid_text = "0x413", dump_path;
  double erase_scale = 1.0;
  int fill = 0xFF;
  bool exit_after_go = false;
  SimFaults faults;
  app.add_option("--pid", pid_text, "product id answered by Get ID (chip table entry)");
  app.add_option("--erase-scale", erase_scale, "erase time as a fraction of the datasheet's typical time")->check(CLI::Range(0.0, 10.0));
  app.add_option("--fill", fill, "flash content at start-up (255 = erased)")->check(CLI::Range(0, 255));
  app.add_option("--dump", dump_path, "write the flash to this file after every Go and at exit");
  app.add_flag("--exit-after-go", exit_after_go, "exit after the first Go");
  app.add_option("--nack-command", faults.nack_command, "NACK the n-th command");
  app.add_option("--nack-write", faults.nack_write, "NACK the n-th Write Memory");
  app.add_option("--drop-in-write", faults.drop_in_write, "lose one byte of the n-th Write Memory");
  app.add_option("--reset-in-write", faults.reset_in_write, "reset in the middle of the n-th Write Memory");
  app.add_option("--nack-erase", faults.nack_erase, "NACK the n-th erase");
  app.add_option("--corrupt-in-read", faults.corrupt_in_read, "flip a bit of the n-th Read Memory reply on the line");
  app.add_option("--hangup-in-erase", faults.hangup_in_erase, "close the pty (an unplugged adapter) during the n-th erase, then exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return softgrasp::tool::parse_exit("softgrasp-sim-bootloader", app, e);  // CLI11_PARSE returned CLI11's codes (109 for an unknown option)
  }

  SimConfig cfg;
  try {
    cfg.pid = static_cast<uint16_t>(std::stoul(pid_text, nullptr, 0));
  } catch (const std::exception&) {
    std::fprintf(stderr, "softgrasp-sim-bootloader: --pid '%s' is not a number\n", pid_text.c_str());
    return 2;
  }
  if (!find_chip(cfg.pid)) {
    std::fprintf(stderr, "softgrasp-sim-bootloader: --pid %s is not in the chip table\n", pid_text.c_str());
    return 2;
  }
  cfg.erase_time_scale = erase_scale;
  cfg.initial_fill = static_cast<uint8_t>(fill);
  cfg.faults = faults;
  SimBootloader dev(cfg, [](double ms) { std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(ms * 1000))); });

  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
    std::perror("softgrasp-sim-bootloader: posix_openpt");
    return 1;
  }
  const char* slave_name = ptsname(master);
  if (!slave_name) {
    std::perror("softgrasp-sim-bootloader: ptsname");
    return 1;
  }
  const std::string slave = slave_name;
  // Hold the slave open ourselves: the master then never sees a hang-up between clients, and the
  // line starts raw (no echo, no CR/LF translation) until a client configures it.
  int slave_fd = ::open(slave.c_str(), O_RDWR | O_NOCTTY);
  if (slave_fd < 0) {
    std::perror("softgrasp-sim-bootloader: open slave");
    return 1;
  }
  termios tio{};
  tcgetattr(slave_fd, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave_fd, TCSANOW, &tio);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  std::printf("%s\n", slave.c_str());
  std::fflush(stdout);

  uint8_t in[512], out[512];
  int rc = 0;
  while (!g_stop) {
    pollfd pf{master, POLLIN, 0};
    const int pr = ::poll(&pf, 1, 100);
    if (pr < 0) {
      if (errno == EINTR) continue;
      rc = 1;
      break;
    }
    if (pr == 0) continue;
    const ssize_t n = ::read(master, in, sizeof in);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EIO) continue;
      rc = 1;
      break;
    }
    for (ssize_t i = 0; i < n; ++i) {
      dev.receive(in[i]);
      // Answer as the device would: each reply goes out before later bytes are looked at.
      std::size_t k;
      while ((k = dev.take_output(out, sizeof out)) > 0)
        if (!write_all(master, out, k)) g_stop = 1;
      if (dev.hung_up()) {
        std::fprintf(stderr, "softgrasp-sim-bootloader: the adapter vanishes (--hangup-in-erase)\n");
        g_stop = 1;
        break;
      }
      if (dev.running()) {
        std::fprintf(stderr, "softgrasp-sim-bootloader: Go 0x%08X\n", dev.go_address());
        if (!dump_flash(dump_path, dev.flash())) std::fprintf(stderr, "softgrasp-sim-bootloader: cannot write %s\n", dump_path.c_str());
        if (exit_after_go) {
          // Let the host read the Go ACK before the pty goes away (a hang-up discards it): drop
          // our own slave descriptor and wait, bounded, until the host closes the port too.
          ::close(slave_fd);
          slave_fd = -1;
          for (int waited_ms = 0; waited_ms < 3000; waited_ms += 10) {
            pollfd hup{master, POLLIN, 0};
            if (::poll(&hup, 1, 10) > 0) {
              if (hup.revents & (POLLHUP | POLLERR)) break;
              uint8_t sink[64];
              if (::read(master, sink, sizeof sink) < 0 && errno == EIO) break;  // the application ignores bytes
            }
          }
          g_stop = 1;
          break;
        }
        dev.reboot();
      }
    }
  }
  if (!dump_flash(dump_path, dev.flash())) {
    std::fprintf(stderr, "softgrasp-sim-bootloader: cannot write %s\n", dump_path.c_str());
    rc = 1;
  }
  const SimCounters& c = dev.counters();
  std::fprintf(stderr, "softgrasp-sim-bootloader: %d commands, %d writes, %d reads, %d erases, %d NACKs, %d resets\n", c.commands,
               c.writes, c.reads, c.erases, c.nacks, c.resets);
  if (slave_fd >= 0) ::close(slave_fd);
  ::close(master);
  return rc;
}
