// softgrasp log FILE [--lcm-url URL] [--channels REGEX] [--duration S]: record LCM traffic
// (lcm-logger underneath, host/softgrasp/comm/log_record.hpp) until --duration has passed or
// Ctrl-C; FILE appears only once the log is closed. Then a line per channel with its count, and
// what was lost and where (comm/log_loss.hpp): exit 1 when anything was, unless --allow-loss.
#include <csignal>
#include <cstdio>

#include "command.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/log_record.hpp"

namespace {
volatile std::sig_atomic_t g_log_stop = 0;
void on_log_signal(int) { g_log_stop = 1; }
}  // namespace

softgrasp::cli::Command add_log_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string lcm_url = channels::kDefaultUrl, regex = channels::kAllRegex;
    double duration_s = 0;
    bool allow_loss = false;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  CLI::App* p = parent.add_subcommand("log", "Record LCM traffic into a log file (lcm-logger)");
  c.app = p;
  p->add_option("FILE", *c.file, "the LCM log to write (replaced if it exists)")->required();
  p->add_option("--lcm-url", a->lcm_url, "LCM provider (default udpm://239.255.76.67:7667?ttl=0)");
  p->add_option("--channels", a->regex, "channels to record, a regular expression (default SOFTGRASP_.*)");
  p->add_option("--duration", a->duration_s, "stop after this many seconds (default: at Ctrl-C)")->check(CLI::NonNegativeNumber);
  p->add_flag("--allow-loss", a->allow_loss, "exit 0 even when messages were lost (they are still reported)");
  c.run = [a, file = c.file]() {
    comm::LogRecordOptions o;
    o.lcm_url = a->lcm_url;
    o.channels_regex = a->regex;
    o.duration_s = a->duration_s;
    o.stop = &g_log_stop;
    struct sigaction sa{}, old_int{}, old_term{};
    sa.sa_handler = on_log_signal;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    if (a->duration_s <= 0) std::fprintf(stderr, "softgrasp log: recording %s into %s; Ctrl-C stops\n", a->regex.c_str(), file->c_str());
    comm::LogRecordResult r;
    try {
      r = comm::record_lcm_log(*file, o);
    } catch (...) {
      sigaction(SIGINT, &old_int, nullptr);
      sigaction(SIGTERM, &old_term, nullptr);
      throw;
    }
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    char b[160];
    std::snprintf(b, sizeof b, "log %s: %lld events in %.1f s\n", file->c_str(), static_cast<long long>(r.events), r.seconds);
    std::string text = b;
    for (const auto& [ch, n] : r.per_channel) {
      std::snprintf(b, sizeof b, "  %-28s %8lld\n", ch.c_str(), static_cast<long long>(n));
      text += b;
    }
    cli::print(text);
    if (r.loss.any()) {
      std::fprintf(stderr, "softgrasp log: messages were LOST while recording %s:\n%s%s", file->c_str(), r.loss.describe().c_str(),
                   a->allow_loss ? "" : "(the log is written; --allow-loss exits 0)\n");
      if (!a->allow_loss) return 1;
    }
    return cli::kExitOk;
  };
  return c;
}
