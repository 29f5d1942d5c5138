#include "softgrasp/comm/log_record.hpp"

#include <fcntl.h>
#include <regex.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_log_reader.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/comm/tied_child.hpp"
#include "softgrasp/common/error.hpp"


namespace softgrasp::comm {
namespace {

bool executable(const std::string& p) { return !p.empty() && access(p.c_str(), X_OK) == 0; }

std::string find_logger(const std::string& wanted) {
  if (!wanted.empty()) return wanted;
#ifdef SOFTGRASP_LCM_LOGGER
  if (executable(SOFTGRASP_LCM_LOGGER)) return SOFTGRASP_LCM_LOGGER;
#endif
  if (const char* path = std::getenv("PATH")) {
    std::string s = path;
    size_t b = 0;
    while (b <= s.size()) {
      const size_t e = s.find(':', b);
      const std::string dir = s.substr(b, e == std::string::npos ? std::string::npos : e - b);
      if (executable(dir + "/lcm-logger")) return dir + "/lcm-logger";
      if (e == std::string::npos) break;
      b = e + 1;
    }
  }
  throw InputError("", "lcm-logger not found: install Debian's liblcm-bin (make deps)");
}

std::string slurp(const std::string& p) {
  std::string s;
  if (std::FILE* f = std::fopen(p.c_str(), "rb")) {
    char b[512];
    size_t n;
    while ((n = std::fread(b, 1, sizeof b, f)) > 0 && s.size() < 4096) s.append(b, n);
    std::fclose(f);
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The whole file ("" when unreadable): lcm-logger's output, for its drop reports.
std::string slurp_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Waits up to timeout_us for the child; true when it exited (status in *st).
bool wait_child(pid_t pid, int64_t timeout_us, int* st) {
  const int64_t end = monotonic_us() + timeout_us;
  while (true) {
    const pid_t r = waitpid(pid, st, WNOHANG);
    if (r == pid) return true;
    if (r < 0 && errno != EINTR) return true;
    if (monotonic_us() >= end) return false;
    usleep(10000);
  }
}

}  // namespace

LogRecordResult summarize_lcm_log(const std::string& path) {
  struct stat sb{};
  if (stat(path.c_str(), &sb) != 0) throw InputError("", "cannot read '" + path + "'");
  LogRecordResult r;
  if (sb.st_size == 0) return r;
  LcmLogReader log(path);  // lengths checked against the file (liblcm's reader trusts them)
  int64_t t0 = -1, t1 = 0;
  LogEvent ev;
  while (log.next(ev)) {
    ++r.events;
    ++r.per_channel[ev.channel];
    if (t0 < 0) t0 = ev.timestamp_us;
    t1 = ev.timestamp_us;
  }
  r.seconds = t0 < 0 ? 0 : static_cast<double>(t1 - t0) / 1e6;
  return r;
}

LogRecordResult record_lcm_log(const std::string& path, const LogRecordOptions& opt) {
  const std::string url = opt.lcm_url.empty() ? channels::kDefaultUrl : opt.lcm_url;
  const std::string rx = opt.channels_regex.empty() ? channels::kAllRegex : opt.channels_regex;
  regex_t re;
  const int rc = regcomp(&re, rx.c_str(), REG_EXTENDED | REG_NOSUB);
  if (rc != 0) {
    char b[128];
    regerror(rc, &re, b, sizeof b);
    throw InputError("--channels", "'" + rx + "' is not a regular expression: " + b);
  }
  regfree(&re);
  if (url.find("://") == std::string::npos) throw InputError("--lcm-url", "'" + url + "' is not an LCM URL (udpm://GROUP:PORT?ttl=0, file://PATH)");
  const std::string logger = find_logger(opt.logger);
  // lcm-logger -i appends ".00" to its base name (".01" if taken): a unique base beside path.
  const std::string base = path + ".part-" + std::to_string(getpid());
  const std::string written = base + ".00", errfile = base + ".stderr", outfile = base + ".stdout";
  {
    std::FILE* probe = std::fopen(written.c_str(), "wb");
    if (!probe) throw InputError("", "cannot write beside '" + path + "': " + std::strerror(errno));
    std::fclose(probe);
    std::remove(written.c_str());
  }
  const std::string a_url = "--lcm-url=" + url;
  std::vector<std::string> args = {logger, a_url, "-i", "-c", rx, base};
  // Tied to us: its own process group (Ctrl-C reaches us, and we send it the one SIGINT that
  // closes its log) and SIGINT from the kernel if we die, SIGKILL included (tied_child.hpp).
  const pid_t pid = spawn_tied_child(args, outfile, errfile, SIGINT);
  const int64_t t0 = monotonic_us();
  int st = 0;
  bool exited = false;
  // The kernel's drop counter lives with the socket: sampled while lcm-logger runs (every
  // 0.2 s, and last just before it is stopped), the largest value kept.
  int64_t socket_drops = -1, next_sample_us = t0;
  auto sample = [&] { socket_drops = std::max(socket_drops, udp_socket_drops(pid)); };
  while (!exited) {
    if (opt.stop && *opt.stop) break;
    if (opt.duration_s > 0 && monotonic_us() - t0 >= static_cast<int64_t>(opt.duration_s * 1e6)) break;
    exited = wait_child(pid, 20000, &st);
    if (!exited && monotonic_us() >= next_sample_us) {
      sample();
      next_sample_us = monotonic_us() + 200000;
    }
  }
  const double seconds = static_cast<double>(monotonic_us() - t0) / 1e6;
  if (exited) {  // lcm-logger gave up on its own: a URL it cannot open, a file it cannot write
    const std::string why = slurp(errfile);
    std::remove(errfile.c_str());
    std::remove(outfile.c_str());
    std::remove(written.c_str());
    throw InputError("--lcm-url", "lcm-logger stopped after " + std::to_string(seconds).substr(0, 4) + " s" +
                                      (why.empty() ? std::string("") : ": " + why) + " (URL " + url + ")");
  }
  sample();
  kill(pid, SIGINT);
  if (!wait_child(pid, 3000000, &st)) {
    kill(pid, SIGKILL);
    wait_child(pid, 1000000, &st);
  }
  LogLoss loss;
  loss.socket_dropped = socket_drops;
  count_logger_reports(slurp_all(outfile) + "\n" + slurp_all(errfile), loss);
  std::remove(errfile.c_str());
  std::remove(outfile.c_str());
  struct stat sb{};
  if (stat(written.c_str(), &sb) != 0) throw InputError("", "lcm-logger wrote no log (expected " + written + ")");
  if (std::rename(written.c_str(), path.c_str()) != 0) {
    std::remove(written.c_str());
    throw InputError("", "cannot write '" + path + "': " + std::strerror(errno));
  }
  LogRecordResult r = summarize_lcm_log(path);
  r.seconds = seconds;
  if (r.events > 0) count_sequences(path, loss);
  r.loss = loss;
  return r;
}

}  // namespace softgrasp::comm
