// softgrasp-canhub NAME [--dir DIR] [--drop P] [--corrupt P] [--reorder P] [--delay-ms D]
//                  [--seed S] [--log FILE.log] [--faults FILE] [--reorder-hold-ms MS]
// The hub of the simulated CAN bus `sim:NAME` (host/softgrasp/can/can_hub.hpp): binds
// DIR/NAME.hub, forwards every frame to every other node, applies the requested faults with a
// seeded generator, logs forwarded frames in candump format and faults to FILE.faults.
// Prints "softgrasp-canhub: bus NAME ready at PATH" on stdout once bound. Fault settings change
// at run time with `!set KEY=VALUE` control datagrams (sim_hub_control); SIGUSR1 prints the
// counters on stderr; SIGINT/SIGTERM stop it (counters on stderr, exit 0). Exit 2: bad input.
#include <csignal>
#include <cstdio>
#include <iostream>

#include "softgrasp/can/can_hub.hpp"
#include "tool_main.hpp"

namespace {
volatile std::sig_atomic_t g_report = 0;
void on_report(int) { g_report = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"softgrasp-canhub: hub of a simulated CAN bus (sim:NAME)"};
  softgrasp::tool::prepare_app(app, "softgrasp-canhub");
  softgrasp::HubOptions o;
  app.add_option("NAME", o.name, "bus name (sim:NAME)")->required();
  app.add_option("--dir", o.dir, "socket directory (default $SOFTGRASP_CAN_DIR or /tmp/softgrasp-can)");
  app.add_option("--drop", o.faults.drop, "probability a frame is lost")->check(CLI::Range(0.0, 1.0));
  app.add_option("--corrupt", o.faults.corrupt, "probability a frame's SLCAN line is corrupted")->check(CLI::Range(0.0, 1.0));
  app.add_option("--reorder", o.faults.reorder, "probability a frame is swapped with the next one")->check(CLI::Range(0.0, 1.0));
  app.add_option("--delay-ms", o.faults.delay_ms, "delay of every frame [ms]")->check(CLI::Range(0, 10000));
  app.add_option("--seed", o.seed, "seed of the fault generator");
  app.add_option("--log", o.log_path, "candump log of the forwarded frames");
  app.add_option("--faults", o.faults_path, "fault notes (default: the log's name with .faults)");
  app.add_option("--reorder-hold-ms", o.reorder_hold_ms, "longest hold of a reordered frame past its due time [ms]")
      ->check(CLI::Range(0, 60000));
  return softgrasp::tool::run_tool("softgrasp-canhub", app, argc, argv, [&] {
    softgrasp::tool::install_stop_handlers();
    struct sigaction sa {};
    sa.sa_handler = on_report;
    sigaction(SIGUSR1, &sa, nullptr);
    softgrasp::CanHub hub(o);
    std::printf("softgrasp-canhub: bus %s ready at %s\n", o.name.c_str(), hub.path().c_str());
    std::fflush(stdout);
    while (!softgrasp::tool::stop_requested()) {
      hub.poll_once(100);
      if (g_report) {
        g_report = 0;
        std::cerr << "softgrasp-canhub " << o.name << ": " << softgrasp::format_hub_stats(hub.stats()) << " "
                  << softgrasp::format_hub_faults(hub.faults()) << std::endl;
      }
    }
    std::cerr << "softgrasp-canhub " << o.name << ": exit " << softgrasp::format_hub_stats(hub.stats()) << std::endl;
    return 0;
  });
}
