// softgrasp-candump URL [--log FILE] [--iface NAME] [--count N] [--timeout S]
// Prints every frame of a CAN bus (socketcan:, slcan:, sim:) as a candump log line
// ("(SECONDS.USEC) IFACE III#DATA", host/softgrasp/can/can_log.hpp) on stdout, or appends them
// to FILE. Stops after N frames, after S seconds, on SIGINT/SIGTERM, or when the bus goes down
// (exit 1); counters on stderr. Exit 2: bad URL or options.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/can_log.hpp"
#include "tool_main.hpp"

namespace {

// The log's interface name: the SocketCAN interface, the sim bus name, "slcan0" for an adapter.
std::string default_iface(const softgrasp::CanUrl& u) {
  if (u.scheme == "slcan") return "slcan0";
  const size_t slash = u.target.rfind('/');
  return slash == std::string::npos ? u.target : u.target.substr(slash + 1);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"softgrasp-candump: print the frames of a CAN bus in candump log format"};
  softgrasp::tool::prepare_app(app, "softgrasp-candump");
  std::string url, log_path, iface;
  long count = 0;
  double timeout_s = 0;
  app.add_option("URL", url, "socketcan:IFACE, slcan:DEVICE[@BITRATE] or sim:NAME")->required();
  app.add_option("--log", log_path, "write the log to FILE instead of stdout");
  app.add_option("--iface", iface, "interface name written in the log");
  app.add_option("--count", count, "stop after N frames (0 = no limit)")->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", timeout_s, "stop after S seconds (0 = no limit)")->check(CLI::NonNegativeNumber);
  return softgrasp::tool::run_tool("softgrasp-candump", app, argc, argv, [&] {
    softgrasp::tool::install_stop_handlers();
    const softgrasp::CanUrl u = softgrasp::parse_can_url(url);
    if (iface.empty()) iface = default_iface(u);
    if (iface.find_first_of(" \t\n") != std::string::npos) throw softgrasp::InputError("--iface", "no spaces in an interface name");
    std::unique_ptr<softgrasp::CandumpWriter> log;
    if (!log_path.empty()) log = std::make_unique<softgrasp::CandumpWriter>(log_path);
    auto bus = softgrasp::open_can_bus(url);
    const auto t_end = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long long>(timeout_s * 1e6));
    long frames = 0;
    int rc = 0;
    while (!softgrasp::tool::stop_requested() && (count == 0 || frames < count)) {
      if (timeout_s > 0 && std::chrono::steady_clock::now() >= t_end) break;
      softgrasp::CanFrame f;
      const softgrasp::CanStatus s = bus->receive(f, 100);
      if (s == softgrasp::CanStatus::kOk) {
        const auto r = softgrasp::make_log_record(softgrasp::can_log_now_us(), iface, f);
        if (log) {
          log->write(r);
        } else {
          std::printf("%s\n", softgrasp::format_candump_line(r).c_str());
          std::fflush(stdout);
        }
        ++frames;
      } else if (s == softgrasp::CanStatus::kDown) {
        std::cerr << "softgrasp-candump: " << url << ": bus went down\n";
        rc = 1;
        break;
      }
    }
    const softgrasp::CanBusStats st = bus->stats();
    std::cerr << "softgrasp-candump " << url << ": frames=" << frames << " malformed=" << st.rx_malformed
              << " unsupported=" << st.rx_unsupported << " adapter_errors=" << st.adapter_errors << std::endl;
    return rc;
  });
}
