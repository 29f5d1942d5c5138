// `softgrasp log FILE`: records LCM traffic with lcm-logger (Debian's liblcm-bin), started in
// its portable form `lcm-logger --lcm-url=URL -i -c REGEX BASE` (LCM 1.3.1 and 1.5 alike) into
// a temporary name beside FILE, stopped with SIGINT (its clean exit: the log is flushed and
// closed) after the duration or when this process is interrupted, then renamed to FILE, so a
// half-written log never carries the final name. What the recording lost is counted (log_loss.hpp):
// the kernel's drops at lcm-logger's socket (sampled while it runs), lcm-logger's and LCM's own
// drop reports, and the counters of the messages that carry one.
#pragma once

#include <csignal>
#include <cstdint>
#include <map>
#include <string>

#include "softgrasp/comm/log_loss.hpp"

namespace softgrasp::comm {

struct LogRecordOptions {
  std::string lcm_url;          // "" = channels::kDefaultUrl
  std::string channels_regex;   // "" = channels::kAllRegex
  double duration_s = 0;        // 0: until *stop becomes non-zero
  const volatile std::sig_atomic_t* stop = nullptr;  // set by the caller's signal handler
  std::string logger;           // lcm-logger executable; "" = the one found at build time, else PATH
};

struct LogRecordResult {
  int64_t events = 0;
  std::map<std::string, int64_t> per_channel;
  double seconds = 0;
  LogLoss loss;  // what the recording lost, and where (log_loss.hpp); record_lcm_log only
};

/// Throws InputError naming the option (a bad regular expression, no lcm-logger, an LCM URL
/// lcm-logger refuses, an unwritable FILE).
LogRecordResult record_lcm_log(const std::string& path, const LogRecordOptions& opt);

/// Events per channel of a log file (throws InputError when it is not an LCM log).
LogRecordResult summarize_lcm_log(const std::string& path);

}  // namespace softgrasp::comm
