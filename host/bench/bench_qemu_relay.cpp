// bench_qemu_relay [BUILD_DIR]: the serial0 relay of the QEMU target (host/softgrasp/hil/
// can_serial_relay.hpp, qemu_target.hpp) with the real ARM image (BUILD_DIR/firmware/
// softgrasp-qemu.elf, default "build"). Baselines measured in the same run:
//   - direct: QEMU started with the same command line, the test writing SLCAN lines straight
//     into its serial0 socket (no hub, no relay): the emulated USART's own figures;
//   - hub: one frame from a sim: node through the in-process hub to another node.
// Then through QemuTarget (hub -> relay -> serial0):
//   1. latency, bus -> taken by the guest's USART, one SP_POINT (22-byte line) every 10 ms,
//      and under the bridge's nominal setpoint load (COMMAND + 3 SP_POINT + 3 SP_DIR every
//      10 ms = 700 frames/s): median / p99 / max, overruns and expired frames; the ratio of the medians to the
//      direct one;
//   2. the rate serial0 sustains: 3000 SP_POINT frames offered at once (queue large enough),
//      for in-flight bounds of 8 (the default), 16 and 32 lines; no age bound; frames/s, KiB/s and the ratio to the direct rate.
// The emulator's wall clock is approximate (+-3-30 %) and these machines are shared:
// read medians and ratios. Prints "skipped" and exits 0 without qemu or image.
#include <fcntl.h>
#include <linux/sockios.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/can_hub.hpp"
#include "softgrasp/hil/process.hpp"
#include "softgrasp/hil/qemu_target.hpp"
#include "softgrasp_fw/slcan.h"

using namespace softgrasp;

namespace {

using Clock = std::chrono::steady_clock;

double secs() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

struct Figures {
  double median = 0, p99 = 0, max = 0;
  size_t n = 0;
};
Figures figures(std::vector<double> v) {
  Figures f;
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  f.n = v.size();
  f.median = v[v.size() / 2];
  f.p99 = v[std::min(v.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(v.size() - 1) + 0.5))];
  f.max = v.back();
  return f;
}

struct Hub {
  std::unique_ptr<CanHub> hub;
  std::atomic<bool> stop{false};
  std::thread th;
  explicit Hub(const HubOptions& o) : hub(std::make_unique<CanHub>(o)) {
    th = std::thread([this] { hub->run(stop); });
  }
  ~Hub() {
    stop = true;
    th.join();
  }
};

void drain(CanBus& b) {
  CanFrame f{};
  while (b.receive(f, 0) == CanStatus::kOk) {}
}

CanFrame sp_point(int i) {
  CanFrame f{};
  const sg_msg_sp_point_t p = {{0.01f, 0.02f, 0.14f}, false, 0.002f};
  sg_pack_sp_point(static_cast<uint8_t>(i % 3), &p, &f);
  return f;
}
std::string line_of(const CanFrame& f) {
  char l[SG_SLCAN_MAX_LINE];
  return std::string(l, sg_slcan_encode(&f, l, sizeof l));
}

// QEMU on its own sockets, the bench writing serial0 directly; guest output drained.
struct Direct {
  hil::Process proc;
  int fd[4] = {-1, -1, -1, -1};
  std::vector<std::string> socks;
  Direct(const std::string& qemu, const std::string& elf, const std::string& dir) {
    for (int i = 0; i < 4; ++i) socks.push_back(dir + "/direct-s" + std::to_string(i) + ".sock");
    proc.start(hil::QemuTarget::qemu_command(qemu, elf, socks), dir + "/direct.out", dir + "/direct.err", "qemu-system-arm");
    for (int i = 0; i < 4; ++i) {
      sockaddr_un ad{};
      ad.sun_family = AF_UNIX;
      std::snprintf(ad.sun_path, sizeof ad.sun_path, "%s", socks[static_cast<size_t>(i)].c_str());
      const double end = secs() + 10;
      for (;;) {
        fd[i] = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (connect(fd[i], reinterpret_cast<sockaddr*>(&ad), sizeof ad) == 0) break;
        close(fd[i]);
        fd[i] = -1;
        if (secs() > end || !proc.alive()) throw std::runtime_error("direct qemu: no socket " + socks[static_cast<size_t>(i)]);
        usleep(5000);
      }
      fcntl(fd[i], F_SETFL, O_NONBLOCK);
    }
  }
  ~Direct() {
    for (int f : fd)
      if (f >= 0) close(f);
    proc.stop(SIGKILL, 1.0);
    for (const auto& sp : socks) unlink(sp.c_str());
  }
  void pump() {
    char b[4096];
    for (int f : fd)
      while (read(f, b, sizeof b) > 0) {}
  }
  long outq() const {
    int n = 0;
    return ioctl(fd[0], SIOCOUTQ, &n) == 0 ? n : -1;
  }
  // Writes and waits (pumping) until the guest has taken every byte; returns the seconds.
  double write_and_wait(const std::string& bytes) {
    const double t0 = secs();
    size_t at = 0;
    while (at < bytes.size() || outq() > 0) {
      if (at < bytes.size()) {
        const ssize_t w = write(fd[0], bytes.data() + at, bytes.size() - at);
        if (w > 0) at += static_cast<size_t>(w);
      }
      pump();
      if (secs() - t0 > 30) break;
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    return secs() - t0;
  }
};

// Light or nominal load for `seconds` on a fresh target; returns its relay figures.
hil::CanSerialRelayStats load(CanBus& host, hil::QemuTarget& t, bool nominal, double seconds) {
  const double end = secs() + seconds;
  uint8_t seq = 0;
  while (secs() < end) {
    CanFrame f{};
    if (nominal) {
      for (uint8_t k = 0; k < 3; ++k) {
        host.send(sp_point(k), 20);
        const sg_msg_sp_dir_t d = {{-1.0f, 0.0f, 0.0f}, 5.0f};
        sg_pack_sp_dir(k, &d, &f);
        host.send(f, 20);
      }
      const sg_msg_command_t c = {SG_MODE_IDLE, 7, seq, 0, 0, SG_HOLD_FORCE};
      sg_pack_command(&c, &f);
      host.send(f, 20);
    } else {
      host.send(sp_point(seq), 20);
    }
    ++seq;
    const double next = secs() + 0.010;
    while (secs() < next) {
      drain(host);
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return t.relay_stats();
}

// 3000 frames offered at once through the relay; returns frames/s taken by the guest.
double relay_rate(CanBus& host, const std::string& build, const std::string& dir, size_t in_flight, double* kib_s) {
  hil::CanSerialRelayOptions big;
  big.queue_frames = 8192;
  big.in_flight_lines = in_flight;
  big.max_age_ms = 0;  // every offered frame goes through: the rate, not the age bound
  hil::QemuTarget t(build, big);
  t.start({dir, dir, "bench"});
  drain(host);
  const int n = 3000;
  const uint64_t taken0 = t.relay_stats().taken_by_guest;
  const uint64_t bytes0 = t.relay_stats().bytes_to_guest;
  const double t0 = secs();
  for (int i = 0; i < n; ++i) host.send(sp_point(i), 50);
  double t1 = t0;
  while (secs() - t0 < 30.0) {
    drain(host);
    t1 = secs();
    if (t.relay_stats().taken_by_guest - taken0 >= static_cast<uint64_t>(n)) break;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const hil::CanSerialRelayStats s = t.relay_stats();
  t.stop();
  const double dt = t1 - t0;
  *kib_s = static_cast<double>(s.bytes_to_guest - bytes0) / dt / 1024.0;
  return static_cast<double>(s.taken_by_guest - taken0) / dt;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string build = argc > 1 ? argv[1] : "build";
  const std::string elf = build + "/firmware/softgrasp-qemu.elf";
  const std::string qemu = hil::QemuTarget::find_qemu();
  struct stat st {};
  if (qemu.empty() || stat(elf.c_str(), &st) != 0) {
    std::printf("bench_qemu_relay: skipped (qemu-system-arm or %s missing)\n", elf.c_str());
    return 0;
  }
  char tmpl[] = "/tmp/sg_qrelay_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  HubOptions o;
  o.name = "bench";
  o.dir = dir;
  int rc = 0;
  try {
    const std::string line = line_of(sp_point(0));
    // baseline: the USART's own figures
    double direct_median = 0, direct_rate = 0;
    {
      Direct d(qemu, elf, dir);
      const double e = secs() + 0.5;
      while (secs() < e) { d.pump(); usleep(1000); }
      std::vector<double> us;
      for (int i = 0; i < 200; ++i) {
        us.push_back(d.write_and_wait(line) * 1e6);
        const double next = secs() + 0.010;
        while (secs() < next) { d.pump(); usleep(500); }
      }
      const Figures f = figures(us);
      direct_median = f.median;
      std::string burst;
      for (int i = 0; i < 3000; ++i) burst += line_of(sp_point(i));
      const double dt = d.write_and_wait(burst);
      direct_rate = 3000.0 / dt;
      std::printf("direct serial0 (no hub, no relay): one %zu-byte line taken in median %.0f us, p99 %.0f us, max %.0f us (%zu); "
                  "3000 lines in %.3f s = %.0f frames/s, %.1f KiB/s\n",
                  line.size(), f.median, f.p99, f.max, f.n, dt, direct_rate, static_cast<double>(burst.size()) / dt / 1024.0);
    }
    Hub hub(o);
    auto host = open_can_bus("sim:" + dir + "/bench");
    {
      auto peer = open_can_bus("sim:" + dir + "/bench");
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::vector<double> us;
      for (int i = 0; i < 500; ++i) {
        const auto t0 = Clock::now();
        host->send(sp_point(i), 20);
        CanFrame g{};
        if (peer->receive(g, 200) == CanStatus::kOk) us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      }
      const Figures f = figures(us);
      std::printf("hub one-way (sim node -> hub -> sim node): median %.0f us, p99 %.0f us (%zu)\n", f.median, f.p99, f.n);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    drain(*host);
    {
      hil::QemuTarget t(build);
      t.start({dir, dir, "bench"});
      drain(*host);
      const hil::CanSerialRelayStats s = load(*host, t, false, 2.0);
      t.stop();
      std::printf("relay bus -> guest, one SP_POINT every 10 ms: median %.0f us, p99 %.0f us, max %.0f us (%zu), "
                  "median / direct %.2f\n",
                  s.latency_median_us, s.latency_p99_us, s.latency_max_us, s.latency_samples,
                  direct_median > 0 ? s.latency_median_us / direct_median : 0.0);
    }
    {
      hil::QemuTarget t(build);
      t.start({dir, dir, "bench"});
      drain(*host);
      const hil::CanSerialRelayStats s = load(*host, t, true, 3.0);
      t.stop();
      std::printf("relay bus -> guest, nominal setpoint load 700 frames/s: median %.0f us, p99 %.0f us, max %.0f us (%zu), "
                  "%llu overruns, %llu expired, median / direct %.2f\n",
                  s.latency_median_us, s.latency_p99_us, s.latency_max_us, s.latency_samples,
                  static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.expired),
                  direct_median > 0 ? s.latency_median_us / direct_median : 0.0);
    }
    for (size_t in_flight : {size_t{8}, size_t{16}, size_t{32}}) {
      double kib = 0;
      const double rate = relay_rate(*host, build, dir, in_flight, &kib);
      std::printf("serial0 sustained through the relay (in flight %zu lines): %.0f frames/s, %.1f KiB/s, relay / direct %.2f\n",
                  in_flight, rate, kib, direct_rate > 0 ? rate / direct_rate : 0.0);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_qemu_relay: %s\n", e.what());
    rc = 1;
  }
  const std::string cmd = "rm -rf '" + dir + "'";
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "bench_qemu_relay: could not remove %s\n", dir.c_str());
  return rc;
}
