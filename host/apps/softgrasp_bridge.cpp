// softgrasp-bridge --can URL [--lcm-url URL] [--hand-silent-ms MS] [--host-timeout-ms MS]
//                  [--refresh-ms MS] [--duration S] [--quiet]
// Carries the host's LCM messages onto the hand's CAN bus and the hand's telemetry back
// (host/softgrasp/comm/bridge.hpp). Runs until SIGINT/SIGTERM (or --duration); says on stderr
// what happened (hand silent, bus down and back, malformed input, host gone quiet) and keeps
// going. Exit: 0 after a signal or --duration, 2 bad arguments or a bus/LCM that cannot be
// opened at start.
#include <poll.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/slcan_bus.hpp"
#include "softgrasp/serial/serial_port.hpp"
#include "softgrasp/comm/bridge.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/common/error.hpp"
#include "tool_main.hpp"

namespace {

void log_line(const std::string& s) {
  const std::time_t t = std::time(nullptr);
  char ts[32];
  std::strftime(ts, sizeof ts, "%H:%M:%S", std::localtime(&t));
  std::fprintf(stderr, "softgrasp-bridge %s %s\n", ts, s.c_str());
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace softgrasp;
  CLI::App app{"softgrasp-bridge: LCM <-> CAN between the host planner and the hand"};
  softgrasp::tool::prepare_app(app, "softgrasp-bridge");
  std::string can_url, lcm_url = channels::kDefaultUrl;
  int silent_ms = 350, host_ms = 250, refresh_ms = 1000 / static_cast<int>(SG_NOMINAL_SETPOINT_HZ);
  double duration_s = 0;
  bool quiet = false;
  app.add_option("--can", can_url, "the hand's CAN bus: sim:NAME, slcan:DEVICE[@BITRATE] or socketcan:IFACE")->required();
  app.add_option("--lcm-url", lcm_url, "LCM provider (default udpm://239.255.76.67:7667?ttl=0)");
  app.add_option("--hand-silent-ms", silent_ms, "report the hand silent after this long without HAND_HB (default 350)")->check(CLI::Range(50, 60000));
  app.add_option("--host-timeout-ms", host_ms, "stop refreshing COMMAND this long after the last hand_command_t (default 250)")->check(CLI::Range(20, 60000));
  app.add_option("--refresh-ms", refresh_ms, "repeat COMMAND and the setpoints this often while the host is active (default 10; keep it well "
                 "under the hand's 100 ms stale bound)")->check(CLI::Range(1, 1000));
  app.add_option("--duration", duration_s, "stop after this many seconds (default: run until a signal)")->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", quiet, "only problems on stderr, not every transition");
  return tool::run_tool("softgrasp-bridge", app, argc, argv, [&] {
    std::unique_ptr<lcm::LCM> lcm = comm::open_lcm(lcm_url);
    std::unique_ptr<CanBus> bus = open_can_bus(can_url);
    if (can_url.rfind("slcan:", 0) == 0) {
      // A UART-attached adapter at SLCAN's usual 115200 bit/s cannot carry the hand's traffic.
      const std::string device = can_url.substr(6, can_url.find('@') == std::string::npos ? std::string::npos : can_url.find('@') - 6);
      try {
        const std::string w = slcan_capacity_warning(serial_port_info(device), 115200);
        if (!w.empty()) std::cerr << "softgrasp-bridge: warning: " << w << "\n";
      } catch (const InputError&) {
        // the port opened, so it exists; a device libserialport cannot describe gets no advice
      }
    }
    tool::install_stop_handlers();

    comm::BridgeConfig cfg;
    cfg.hand_silent_us = silent_ms * 1000LL;
    cfg.host_timeout_us = host_ms * 1000LL;
    cfg.refresh_us = refresh_ms * 1000LL;
    comm::Bridge bridge(
        *lcm, std::move(bus), [can_url]() { return open_can_bus(can_url); }, cfg,
        [quiet](const std::string& s) {
          if (!quiet || s.rfind("hand: ", 0) != 0) log_line(s);
        });
    log_line("bridging LCM " + lcm_url + " <-> CAN " + can_url);
    const int64_t t0 = comm::monotonic_us();
    while (!tool::stop_requested()) {
      const int64_t now = comm::monotonic_us();
      if (duration_s > 0 && now - t0 >= static_cast<int64_t>(duration_s * 1e6)) break;
      bridge.step(now);
      pollfd fds[2] = {{bridge.lcm_fd(), POLLIN, 0}, {bridge.can_fd(), POLLIN, 0}};
      const int n = bridge.can_fd() >= 0 ? 2 : 1;
      const int timeout_ms = static_cast<int>((bridge.next_deadline_us(comm::monotonic_us()) + 999) / 1000);
      poll(fds, static_cast<nfds_t>(n), timeout_ms);
    }
    const comm::BridgeCounters& c = bridge.counters();
    bridge.publish_status();
    log_line("stopped: CAN rx " + std::to_string(c.can_rx) + " tx " + std::to_string(c.can_tx) + " (failed " +
             std::to_string(c.can_tx_failures) + "), malformed CAN " + std::to_string(c.can_malformed) + ", unknown IDs " +
             std::to_string(c.can_unknown_id) + ", rejected LCM " + std::to_string(c.lcm_malformed) + ", reopens " +
             std::to_string(c.can_reopens));
    return 0;
  });
}
