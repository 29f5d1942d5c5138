#include "softgrasp/comm/log_loss.hpp"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "softgrasp/comm/lcm_log_reader.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/plant_command_t.hpp"

namespace softgrasp::comm {
namespace {

// The inodes of the sockets a process holds: /proc/<pid>/fd/N -> "socket:[INODE]".
std::set<unsigned long> socket_inodes(pid_t pid) {
  std::set<unsigned long> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  DIR* d = opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    char target[64] = {};
    const ssize_t n = readlink((dir + "/" + e->d_name).c_str(), target, sizeof target - 1);
    unsigned long inode = 0;
    if (n > 0 && std::sscanf(target, "socket:[%lu]", &inode) == 1) out.insert(inode);
  }
  closedir(d);
  return out;
}

// Columns of /proc/net/udp (net/ipv4/udp.c, udp4_format_sock; udp6 the same):
//   sl local rem st tx:rx tr:when retrnsmt uid timeout inode ref pointer drops
// Adds the drops of the listed inodes; returns how many of them were found.
int add_drops(const std::string& table, const std::set<unsigned long>& inodes, int64_t& drops) {
  std::ifstream in(table);
  std::string line;
  std::getline(in, line);  // header
  int found = 0;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tok[13];
    int n = 0;
    while (n < 13 && ss >> tok[n]) ++n;
    if (n < 13) continue;
    const unsigned long inode = std::strtoul(tok[9].c_str(), nullptr, 10);
    if (!inodes.count(inode)) continue;
    ++found;
    drops += std::strtoll(tok[12].c_str(), nullptr, 10);
  }
  return found;
}

// The number after `key` that follows each `anchor` on its line, summed.
int64_t sum_after(const std::string& text, const char* anchor, const char* key) {
  int64_t sum = 0;
  for (size_t at = text.find(anchor); at != std::string::npos; at = text.find(anchor, at + 1)) {
    const size_t eol = text.find('\n', at), k = text.find(key, at);
    if (k != std::string::npos && k < eol) sum += std::strtoll(text.c_str() + k + std::strlen(key), nullptr, 10);
  }
  return sum;
}

int64_t count_lines_with(const std::string& text, const char* key) {
  int64_t n = 0;
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) ++n;
  return n;
}

template <class T>
bool counter_of(const LogEvent& ev, int32_t& seq) {
  T m;
  if (decode_checked(ev.data, ev.size, m) != DecodeStatus::kOk) return false;
  seq = m.seq;
  return true;
}

}  // namespace

int64_t LogLoss::sequence_missing() const {
  int64_t n = 0;
  for (const auto& [ch, s] : sequences) n += s.missing;
  return n;
}

int64_t LogLoss::unattributed() const {
  const int64_t counted = std::max<int64_t>(socket_dropped, 0) + fragments_dropped + logger_dropped;
  return std::max<int64_t>(sequence_missing() - counted, 0);
}

bool LogLoss::any() const {
  return socket_dropped > 0 || fragments_dropped > 0 || logger_dropped > 0 || sequence_missing() > 0;
}

std::string LogLoss::describe() const {
  std::string s;
  char b[512];
  if (socket_dropped > 0) {
    std::snprintf(b, sizeof b,
                  "  %lld datagrams dropped by the kernel at lcm-logger's socket (its receive buffer was full: raise "
                  "net.core.rmem_max and add recv_buf_size=BYTES to the LCM URL)\n",
                  static_cast<long long>(socket_dropped));
    s += b;
  }
  if (fragments_dropped > 0) {
    std::snprintf(b, sizeof b, "  %lld fragmented messages dropped by LCM (fragments missing)\n", static_cast<long long>(fragments_dropped));
    s += b;
  }
  if (logger_dropped > 0) {
    std::snprintf(b, sizeof b, "  %lld messages dropped by lcm-logger (it could not write fast enough)\n", static_cast<long long>(logger_dropped));
    s += b;
  }
  if (unattributed() > 0) {
    std::snprintf(b, sizeof b,
                  "  at least %lld messages lost inside lcm-logger after the kernel delivered them (LCM queues at most "
                  "30 per subscription while lcm-logger is behind: give it CPU, e.g. a core of its own or a lower nice value)\n",
                  static_cast<long long>(unattributed()));
    s += b;
  }
  for (const auto& [ch, q] : sequences)
    if (q.missing > 0) {
      std::snprintf(b, sizeof b, "  %s: %lld messages missing by their counters (%lld recorded)\n", ch.c_str(),
                    static_cast<long long>(q.missing), static_cast<long long>(q.received));
      s += b;
    }
  return s;
}

int64_t udp_socket_drops(pid_t pid) {
  const std::set<unsigned long> inodes = socket_inodes(pid);
  if (inodes.empty()) return -1;
  // The process's own view: its network namespace (a test's private one included).
  const std::string net = "/proc/" + std::to_string(pid) + "/net/";
  int64_t drops = 0;
  const int found = add_drops(net + "udp", inodes, drops) + add_drops(net + "udp6", inodes, drops);
  return found > 0 ? drops : -1;
}

void count_logger_reports(const std::string& text, LogLoss& loss) {
  // lcm-logger 1.3.1 (lcm-logger.c): "Can't write to log fast enough.  Dropped %d packet%s";
  // liblcm's udpm provider (lcm_udpm.c): "Dropping message (missing %d fragments)", one per message.
  loss.logger_dropped += sum_after(text, "write to log fast enough", "Dropped ");
  loss.fragments_dropped += count_lines_with(text, "Dropping message (missing");
}

void count_sequences(const std::string& log_path, LogLoss& loss) {
  LcmLogReader log(log_path);
  std::map<std::string, int32_t> last;
  LogEvent ev;
  while (log.next(ev)) {
    int32_t seq = 0;
    if (!counter_of<softgrasp::hand_setpoints_t>(ev, seq) && !counter_of<softgrasp::plant_command_t>(ev, seq)) continue;
    SequenceCount& c = loss.sequences[ev.channel];
    const auto it = last.find(ev.channel);
    // A step forward by more than one: the numbers between were lost. Back or equal: a new
    // sender (or a restarted one) - a new run. Forward by more than 2^30: not a loss either.
    if (it != last.end() && seq > it->second + 1 && static_cast<int64_t>(seq) - it->second <= (int64_t(1) << 30))
      c.missing += static_cast<int64_t>(seq) - it->second - 1;
    last[ev.channel] = seq;
    ++c.received;
  }
}

}  // namespace softgrasp::comm
