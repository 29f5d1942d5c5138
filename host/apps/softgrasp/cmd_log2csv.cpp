// softgrasp log2csv LOG --out DIR [--t0 channel|log|SECONDS] [--plot]: decode an LCM log into
// one CSV per channel with softgrasp's types (host/softgrasp/comm/log_csv.hpp); t_s counts from
// each channel's first event (default), the log's first event, or an instant of the log's clock; --plot also draws DIR/forces.png and
// DIR/joints.png. Exit 0; 1 when part of the log was lost (bytes skipped after a bad event
// header, a truncated end: the CSVs hold the rest) unless --allow-loss; 2 when LOG is not an
// LCM log or DIR cannot be written.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "command.hpp"
#include "softgrasp/comm/log_csv.hpp"
#include "softgrasp/common/error.hpp"

softgrasp::cli::Command add_log2csv_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string out, t0 = "channel";
    bool plot = false, allow_loss = false;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  CLI::App* p = parent.add_subcommand("log2csv", "Decode an LCM log into one CSV per channel (and plots)");
  c.app = p;
  p->add_option("LOG", *c.file, "LCM log file (softgrasp log, lcm-logger)")->required();
  p->add_option("--out", a->out, "directory for CHANNEL.csv (created if missing)")->required();
  p->add_option("--t0", a->t0,
                "where t_s = 0: channel (each channel's first event; default), log (the log's first event) or "
                "SECONDS (an instant of the log's clock, seconds since the epoch)");
  p->add_flag("--plot", a->plot, "also draw forces.png and joints.png into the directory");
  p->add_flag("--allow-loss", a->allow_loss, "exit 0 even when bytes of the log were skipped or its end is truncated");
  c.run = [a, file = c.file]() {
    comm::LogCsvOptions o;
    if (a->t0 == "log") {
      o.origin = comm::LogCsvOptions::Origin::kLog;
    } else if (a->t0 != "channel") {
      char* end = nullptr;
      const double t0 = std::strtod(a->t0.c_str(), &end);
      if (a->t0.empty() || *end != '\0' || !std::isfinite(t0) || t0 < 0 || t0 > 9.2e12)
        throw InputError("--t0", "expected channel, log or seconds since the epoch (e.g. 1766389200.25), got '" + a->t0 + "'");
      o.origin = comm::LogCsvOptions::Origin::kGiven;
      o.t0_us = static_cast<int64_t>(std::llround(t0 * 1e6));
    }
    const comm::LogCsvResult r = comm::log_to_csv(*file, a->out, o);
    char b[256];
    std::string text = *file + ": " + std::to_string(r.events) + " events, " + std::to_string(r.unknown_type) + " of unknown types, " +
                       std::to_string(r.malformed) + " malformed";
    if (r.skipped_regions > 0)
      text += ", " + std::to_string(r.skipped_bytes) + " bytes skipped in " + std::to_string(r.skipped_regions) + " places (" +
              std::to_string(r.events_lost) + " events lost)";
    if (!r.truncation.empty()) text += ", truncated";
    text += "\n";
    for (const auto& [ch, info] : r.channels) {
      std::snprintf(b, sizeof b, "  %-26s %-20s %8lld rows  %s\n", ch.c_str(), info.type.c_str(), static_cast<long long>(info.rows),
                    info.file.c_str());
      text += b;
    }
    for (const std::string& n : r.notes) text += "  note: " + n + "\n";
    if (a->plot)
      for (const std::string& png : comm::plot_log_csv(r, a->out)) text += "  plot " + png + "\n";
    cli::print(text);
    if (r.data_lost() && !a->allow_loss) {
      std::fprintf(stderr, "softgrasp log2csv: %s: data lost (%s); the CSVs hold the rest; --allow-loss accepts that\n", file->c_str(),
                   r.truncation.empty() ? (std::to_string(r.skipped_bytes) + " bytes skipped").c_str() : "the log is truncated");
      return cli::kExitInfeasible;
    }
    return cli::kExitOk;
  };
  return c;
}
