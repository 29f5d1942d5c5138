// CAN frame logs in can-utils' candump format (`candump -l`, read by canplayer and log2asc):
//   (1436509052.249713) can0 123#DEADBEEF
// one frame per line: wall-clock time in seconds with 6 decimals, interface name, then the
// frame as can-utils' lib.c prints it: 3 hex digits for a standard ID or 8 for an extended one,
// '#', the data bytes as upper-case hex pairs; a remote frame is `123#R` (with its DLC digit
// appended when not zero, `123#R4`). Reading also accepts what can-utils accepts around that:
// '.' between data bytes, lower-case hex, padding spaces before the interface name, and the
// direction flag (" R" / " T") that asc2log and candump -x append. CAN FD (`##`) and error
// frames are rejected with a message naming the line.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "softgrasp/can/can_bus.hpp"

namespace softgrasp {

// One line of a candump log. Wider than CanFrame: a log may hold extended and remote frames.
struct CanLogRecord {
  int64_t time_us = 0;  // since the Unix epoch [us]
  std::string iface;
  uint32_t id = 0;
  bool extended = false;
  bool remote = false;
  uint8_t dlc = 0;
  uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

bool operator==(const CanLogRecord& a, const CanLogRecord& b);

// Wall-clock time [us since the epoch] as candump stamps it.
int64_t can_log_now_us();

CanLogRecord make_log_record(int64_t time_us, const std::string& iface, const CanFrame& f);
// The CanFrame of a record; false for extended or remote frames (CanFrame has neither).
bool log_record_to_frame(const CanLogRecord& r, CanFrame& f);

// The line without its newline.
std::string format_candump_line(const CanLogRecord& r);
// Parses one line (a trailing CR/LF is ignored). On failure returns false and says why in
// *why (which byte, what was expected).
bool parse_candump_line(const std::string& line, CanLogRecord& out, std::string* why);
// Reads a whole log; throws InputError("FILE:LINE", why) on the first bad line or when the
// file cannot be read. Empty lines are skipped.
std::vector<CanLogRecord> read_candump_log(const std::string& path);

// Appends complete lines to a log file (flushed per line, so a reader or a crash never sees
// half a line). Opening an existing path truncates it. Throws InputError naming the path.
class CandumpWriter {
 public:
  explicit CandumpWriter(const std::string& path);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;
  void write(const CanLogRecord& r);
  const std::string& path() const { return path_; }
  uint64_t lines() const { return lines_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t lines_ = 0;
};

}  // namespace softgrasp
