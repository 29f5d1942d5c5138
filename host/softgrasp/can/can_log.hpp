// CAN frame logs in can-utils' candump format (`candump -l`, read by canplayer and log2asc):
//   (1436509052.249713) can0 123#DEADBEEF
// one frame per line: wall-clock time in seconds with 6 decimals, interface name, then the
// frame as can-utils' lib.c prints it: 3 hex digits for a standard ID or 8 for an extended one,
// '#', the data bytes as upper-case hex pairs; a remote frame is `123#R` (with its DLC digit
// appended when not zero, `123#R4`). Reading also accepts what can-utils accepts around that:
// '.' between data bytes, lower-case hex, padding spaces before the interface name, and the
// direction flag (" R" / " T") that asc2log and candump -x append. CAN FD frames
// (`123##<flags nibble><up to 64 bytes>`) and error frames (`candump -e`: an 8-digit ID with
// CAN_ERR_FLAG 0x20000000 set, the error class in the ID and details in the data) are read
// and marked (fd, error), so that a player can skip and count them; the host protocol uses
// neither.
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
  bool fd = false;        // CAN FD frame (`##`): dlc up to 64, fd_flags the flags nibble
  uint8_t fd_flags = 0;
  bool error = false;     // error frame: id holds the error class (without CAN_ERR_FLAG)
  uint8_t dlc = 0;        // data length [bytes]: <= 8, or <= 64 for CAN FD
  uint8_t data[64] = {};
};

bool operator==(const CanLogRecord& a, const CanLogRecord& b);

// Wall-clock time [us since the epoch] as candump stamps it.
int64_t can_log_now_us();

CanLogRecord make_log_record(int64_t time_us, const std::string& iface, const CanFrame& f);
// The CanFrame of a record; false for extended, remote, CAN FD or error frames (CanFrame has none of them).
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
