// softgrasp log2csv LOG --out DIR [--plot]: decode an LCM log into one CSV per channel with
// softgrasp's types (host/softgrasp/comm/log_csv.hpp); --plot also draws DIR/forces.png and
// DIR/joints.png. Exit 0, or 2 when LOG is not an LCM log or DIR cannot be written.
#include <cstdio>

#include "command.hpp"
#include "softgrasp/comm/log_csv.hpp"

softgrasp::cli::Command add_log2csv_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string out;
    bool plot = false;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  CLI::App* p = parent.add_subcommand("log2csv", "Decode an LCM log into one CSV per channel (and plots)");
  c.app = p;
  p->add_option("LOG", *c.file, "LCM log file (softgrasp log, lcm-logger)")->required();
  p->add_option("--out", a->out, "directory for CHANNEL.csv (created if missing)")->required();
  p->add_flag("--plot", a->plot, "also draw forces.png and joints.png into the directory");
  c.run = [a, file = c.file]() {
    const comm::LogCsvResult r = comm::log_to_csv(*file, a->out);
    char b[256];
    std::snprintf(b, sizeof b, "%s: %lld events, %lld of unknown types, %lld malformed\n", file->c_str(),
                  static_cast<long long>(r.events), static_cast<long long>(r.unknown_type), static_cast<long long>(r.malformed));
    std::string text = b;
    for (const auto& [ch, info] : r.channels) {
      std::snprintf(b, sizeof b, "  %-26s %-20s %8lld rows  %s\n", ch.c_str(), info.type.c_str(), static_cast<long long>(info.rows),
                    info.file.c_str());
      text += b;
    }
    for (const std::string& n : r.notes) text += "  note: " + n + "\n";
    if (a->plot)
      for (const std::string& png : comm::plot_log_csv(r, a->out)) text += "  plot " + png + "\n";
    cli::print(text);
    return cli::kExitOk;
  };
  return c;
}
