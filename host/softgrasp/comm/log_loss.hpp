// What a recording lost, counted where it is lost (issue 17, item 9: `softgrasp log` dropped
// 86 % of a 50 kHz burst without a word). A message on its way from a publisher to lcm-logger's
// file can be lost at four places; the first three are counted by the one that knows:
//   1. the kernel, when the logger's UDP receive buffer is full: the `drops` column of
//      /proc/<pid>/net/udp (and udp6) for the sockets the logger holds (/proc/<pid>/fd);
//   2. LCM, when a fragmented message misses fragments ("Dropping message (missing N
//      fragments)" on lcm-logger's stderr);
//   3. lcm-logger, when its writer falls behind by more than --max-unwritten-mb ("Can't write
//      to log fast enough.  Dropped N packets" on its stdout);
//   4. LCM inside lcm-logger, after the kernel delivered the datagram: each subscription queues
//      at most 30 messages while its handler is behind (LCM 1.3's default; lcm-logger 1.3.1
//      does not raise it: it imports no lcm_subscription_set_queue_capacity) and drops the
//      rest without a word. Nobody counts these; they are what the counters miss beyond 1-3.
// Independently of where, the messages that carry a sender's counter that grows by one per
// message (hand_setpoints_t.seq, plant_command_t.seq: lcm_types/) show the loss in the log
// itself: numbers missing between the first and the last one recorded, per channel. A counter
// that goes back (a sender restarted) starts a new run, counted from there.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <map>
#include <string>

namespace softgrasp::comm {

struct SequenceCount {
  int64_t received = 0;  // messages with a counter
  int64_t missing = 0;   // numbers skipped between consecutive ones
};

struct LogLoss {
  int64_t socket_dropped = -1;    // datagrams the kernel dropped at the logger's sockets; -1: unknown
  int64_t fragments_dropped = 0;  // messages LCM dropped for missing fragments
  int64_t logger_dropped = 0;     // messages lcm-logger dropped behind its writer
  std::map<std::string, SequenceCount> sequences;  // per channel whose type carries a counter

  int64_t sequence_missing() const;
  /// Messages missing by the counters beyond what places 1-3 counted: lost inside lcm-logger
  /// (place 4). A lower bound: the kernel's drops may include channels without a counter.
  int64_t unattributed() const;
  /// Anything lost at any of the places above.
  bool any() const;
  /// One line per place that lost something ("" when nothing was lost).
  std::string describe() const;
};

/// Sum of the kernel's drop counters over the UDP sockets process `pid` holds; -1 when /proc
/// does not tell (no such process, no UDP socket, not readable).
int64_t udp_socket_drops(pid_t pid);

/// Adds lcm-logger's and LCM's own drop reports found in the logger's output text.
void count_logger_reports(const std::string& text, LogLoss& loss);

/// Adds the per-channel counters of the messages in an LCM log (read with LcmLogReader).
void count_sequences(const std::string& log_path, LogLoss& loss);

}  // namespace softgrasp::comm
