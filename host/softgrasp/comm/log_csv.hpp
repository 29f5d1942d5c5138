// `softgrasp log2csv LOG --out DIR`: an LCM log file (lcm-logger's event log) decoded into one
// CSV per channel with the generated types. The decoder is chosen per message by its 8-byte
// fingerprint (a table of every softgrasp type), so channel names do not matter; each row
// starts with t_s (time since the channel's first event [s], or since the log's first event,
// or since a given instant: LogCsvOptions), then the message's fields in their .lcm order with
// their names (which carry the units). Numbers are written with %.17g: every bit of a double. The columns are generated from
// lcm_types/*.lcm by tools/lcm_csv_gen.py, so a new field or message needs no edit here:
//   scalar -> one column (boolean 0/1, string quoted); array name[3][3] -> name_i_j;
//   nested struct -> its fields under their own names, an array of them finger[3] with the
//   element index after the member name (p_HC_m_<finger>_<axis>); a variable-length array of
//   structs (grasp_plan_t.contacts) -> one row per element, the other fields repeated, plus an
//   index column named as the array without its trailing s (contact), right after t_s: time,
//   then the index, then the values, as in the HIL and sim CSVs (which index by column name).
// Unknown types, malformed messages and a channel that changes type are counted and reported,
// never fatal. The log is read by lcm_log_reader.hpp: after a bad event header it resumes at
// the next good one, and what was skipped (and a truncated end) is reported (data_lost).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace softgrasp::comm {

struct LogCsvChannel {
  std::string type;   // "hand_state_t"
  std::string file;   // path of its CSV
  int64_t rows = 0;
};

struct LogCsvResult {
  int64_t events = 0;
  int64_t unknown_type = 0;   // fingerprint of no softgrasp type (e.g. someone else's channel)
  int64_t malformed = 0;      // truncated, trailing bytes, or a channel whose type changed
  std::map<std::string, LogCsvChannel> channels;
  std::vector<std::string> notes;  // one line per skipped channel or problem
  // Framing (lcm_log_reader.hpp): bytes skipped between a bad event header and the next good
  // one, in how many places, the events lost there by their numbers, and a cut last event.
  int64_t skipped_bytes = 0, skipped_regions = 0, events_lost = 0;
  std::string truncation;  // non-empty: the file ends inside an event (what and where)
  /// Bytes of the log that did not become events: exit 1 from log2csv unless --allow-loss.
  bool data_lost() const { return skipped_bytes > 0 || !truncation.empty(); }
};

/// Where t_s = 0 is: the channel's first event (default: in an lcm-logger log another channel's
/// message may come a second earlier), the log's first event, or a given instant.
struct LogCsvOptions {
  enum class Origin { kChannel, kLog, kGiven } origin = Origin::kChannel;
  int64_t t0_us = 0;  ///< kGiven: the instant [us since the epoch, the log's clock]
};

/// Decodes log_path into out_dir/<CHANNEL>.csv (the directory is created if missing; every
/// file is written atomically). Throws InputError naming the file when it is not an LCM log.
LogCsvResult log_to_csv(const std::string& log_path, const std::string& out_dir, const LogCsvOptions& options = {});

/// Type names and fingerprints of every message type the decoder knows.
std::vector<std::pair<std::string, int64_t>> known_types();

/// Draws out_dir/forces.png (normal force and force components per finger, from the
/// fingertip_wrench_t channel) and out_dir/joints.png (joint angles per finger, from the
/// hand_state_t channel) through io/plot.hpp. Returns the PNG paths written; throws
/// InputError when the log held neither channel.
std::vector<std::string> plot_log_csv(const LogCsvResult& r, const std::string& out_dir, const std::string& format = "png");

}  // namespace softgrasp::comm
