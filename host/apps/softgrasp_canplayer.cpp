// softgrasp-canplayer FILE URL [--iface NAME] [--no-timing]
// Replays a candump log (can-utils' format, host/softgrasp/can/can_log.hpp) onto a CAN bus with
// the log's relative timing (or as fast as the bus takes them with --no-timing). The whole log
// is read and checked before the first frame goes out: a bad line is reported as FILE:LINE and
// nothing is sent (exit 2). Extended, remote, CAN FD and error frames (a `candump -e` log), which
// the host protocol does not use, are skipped and counted by kind. Exit 1 when the bus goes down
// or frames time out.
#include <chrono>
#include <iostream>
#include <thread>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/can_log.hpp"
#include "tool_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"softgrasp-canplayer: replay a candump log onto a CAN bus"};
  softgrasp::tool::prepare_app(app, "softgrasp-canplayer");
  std::string file, url, iface;
  bool no_timing = false;
  app.add_option("FILE", file, "candump log")->required();
  app.add_option("URL", url, "socketcan:IFACE, slcan:DEVICE[@BITRATE] or sim:NAME")->required();
  app.add_option("--iface", iface, "replay only the frames of this interface of the log");
  app.add_flag("--no-timing", no_timing, "send back to back instead of with the log's timing");
  return softgrasp::tool::run_tool("softgrasp-canplayer", app, argc, argv, [&] {
    const auto records = softgrasp::read_candump_log(file);
    auto bus = softgrasp::open_can_bus(url);
    long sent = 0, skipped = 0, timeouts = 0, n_ext = 0, n_rtr = 0, n_fd = 0, n_err = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const int64_t first_us = records.empty() ? 0 : records.front().time_us;
    for (const auto& r : records) {
      if (!iface.empty() && r.iface != iface) continue;
      softgrasp::CanFrame f;
      if (!softgrasp::log_record_to_frame(r, f)) {
        ++skipped;
        ++(r.error ? n_err : r.fd ? n_fd : r.remote ? n_rtr : n_ext);
        continue;
      }
      if (!no_timing && r.time_us > first_us)
        std::this_thread::sleep_until(t0 + std::chrono::microseconds(r.time_us - first_us));
      const softgrasp::CanStatus s = bus->send(f, 1000);
      if (s == softgrasp::CanStatus::kOk) {
        ++sent;
      } else if (s == softgrasp::CanStatus::kDown) {
        std::cerr << "softgrasp-canplayer: " << url << ": bus went down after " << sent << " frames\n";
        return 1;
      } else {
        ++timeouts;
      }
    }
    std::cerr << "softgrasp-canplayer " << file << " -> " << url << ": sent=" << sent
              << " skipped=" << skipped << " (extended " << n_ext << ", remote " << n_rtr << ", CAN FD " << n_fd
              << ", error " << n_err << ") timeouts=" << timeouts << std::endl;
    return timeouts ? 1 : 0;
  });
}
