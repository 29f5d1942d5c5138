// candump log lines (see can_log.hpp); the layout follows can-utils' lib.c
// (sprint_canframe / parse_canframe) and candump.c ("(%010ld.%06ld) %s %s").
#include "softgrasp/can/can_log.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>

#include "softgrasp/common/error.hpp"

namespace softgrasp {

namespace {

int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

std::string at(size_t pos) { return "byte " + std::to_string(pos + 1) + ": "; }

}  // namespace

bool operator==(const CanLogRecord& a, const CanLogRecord& b) {
  return a.time_us == b.time_us && a.iface == b.iface && a.id == b.id && a.extended == b.extended &&
         a.remote == b.remote && a.fd == b.fd && a.error == b.error && a.dlc == b.dlc &&
         (!a.fd || a.fd_flags == b.fd_flags) &&
         (a.remote || std::memcmp(a.data, b.data, a.dlc) == 0);
}

int64_t can_log_now_us() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<int64_t>(t.tv_sec) * 1000000 + t.tv_nsec / 1000;
}

CanLogRecord make_log_record(int64_t time_us, const std::string& iface, const CanFrame& f) {
  CanLogRecord r;
  r.time_us = time_us;
  r.iface = iface;
  r.id = f.id;
  r.dlc = f.dlc > 8 ? 8 : f.dlc;
  std::memcpy(r.data, f.data, r.dlc);
  return r;
}

bool log_record_to_frame(const CanLogRecord& r, CanFrame& f) {
  if (r.extended || r.remote || r.fd || r.error || r.id > 0x7FF || r.dlc > 8) return false;
  std::memset(&f, 0, sizeof f);
  f.id = static_cast<uint16_t>(r.id);
  f.dlc = r.dlc;
  std::memcpy(f.data, r.data, r.dlc);
  return true;
}

std::string format_candump_line(const CanLogRecord& r) {
  static const char kHex[] = "0123456789ABCDEF";
  char head[64];
  const int64_t s = r.time_us / 1000000, us = r.time_us % 1000000;
  std::snprintf(head, sizeof head, "(%010lld.%06lld) ", static_cast<long long>(s), static_cast<long long>(us));
  std::string out = head;
  out += r.iface;
  out += ' ';
  char id[16];
  if (r.error) std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>((r.id & 0x1FFFFFFFu) | 0x20000000u));
  else if (r.extended) std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>(r.id & 0x1FFFFFFFu));
  else std::snprintf(id, sizeof id, "%03X", static_cast<unsigned>(r.id & 0x7FFu));
  out += id;
  out += '#';
  const unsigned n = r.dlc > (r.fd ? 64 : 8) ? (r.fd ? 64 : 8) : r.dlc;
  if (r.fd) {
    out += '#';
    out += kHex[r.fd_flags & 0xF];
  }
  if (r.remote) {
    out += 'R';
    if (n) out += kHex[n];
    return out;
  }
  for (unsigned i = 0; i < n; ++i) {
    out += kHex[r.data[i] >> 4];
    out += kHex[r.data[i] & 0xF];
  }
  return out;
}

bool parse_candump_line(const std::string& text, CanLogRecord& out, std::string* why) {
  std::string line = text;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  CanLogRecord r;
  size_t p = 0;
  const size_t n = line.size();
  if (p >= n || line[p] != '(') return fail(why, at(p) + "expected '(' starting the timestamp, as in \"(1436509052.249713) can0 123#DEADBEEF\"");
  ++p;
  int64_t sec = 0;
  size_t digits = 0;
  for (; p < n && line[p] >= '0' && line[p] <= '9'; ++p, ++digits) {
    if (digits >= 12) return fail(why, at(p) + "timestamp seconds too long");
    sec = sec * 10 + (line[p] - '0');
  }
  if (digits == 0 || p >= n || line[p] != '.') return fail(why, at(p) + "expected SECONDS.MICROSECONDS in the timestamp");
  ++p;
  int64_t usec = 0;
  digits = 0;
  for (; p < n && line[p] >= '0' && line[p] <= '9'; ++p, ++digits) usec = usec * 10 + (line[p] - '0');
  if (digits != 6) return fail(why, at(p) + "expected 6 digits of microseconds in the timestamp");
  if (p >= n || line[p] != ')') return fail(why, at(p) + "expected ')' closing the timestamp");
  ++p;
  r.time_us = sec * 1000000 + usec;
  if (p >= n || line[p] != ' ') return fail(why, at(p) + "expected a space before the interface name");
  while (p < n && line[p] == ' ') ++p;
  const size_t i0 = p;
  while (p < n && line[p] != ' ' && line[p] != '\t') ++p;
  r.iface = line.substr(i0, p - i0);
  if (r.iface.empty()) return fail(why, at(p) + "missing interface name");
  if (p >= n || line[p] != ' ') return fail(why, at(p) + "expected a space and the frame (III#DATA) after the interface name");
  while (p < n && line[p] == ' ') ++p;
  const size_t f0 = p;
  while (p < n && line[p] != ' ') ++p;
  const std::string fr = line.substr(f0, p - f0);
  // Optional direction flag (asc2log, candump -x): " R" or " T", nothing else after it.
  while (p < n && line[p] == ' ') ++p;
  if (p < n) {
    if ((line[p] == 'R' || line[p] == 'T') && p + 1 == n) {
      // accepted and ignored
    } else {
      return fail(why, at(p) + "unexpected text after the frame");
    }
  }
  const size_t hash = fr.find('#');
  if (hash == std::string::npos) return fail(why, at(f0) + "expected III#DATA (no '#' in \"" + fr + "\")");
  if (hash != 3 && hash != 8) return fail(why, at(f0) + "CAN ID must be 3 hex digits (standard) or 8 (extended), got \"" + fr.substr(0, hash) + "\"");
  uint32_t id = 0;
  for (size_t k = 0; k < hash; ++k) {
    const int v = hexval(fr[k]);
    if (v < 0) return fail(why, at(f0 + k) + "CAN ID has a non-hex character");
    id = (id << 4) | static_cast<uint32_t>(v);
  }
  r.extended = hash == 8;
  if (r.extended) {
    if (id & 0x20000000u) {  // candump -e: an error frame; class in the ID, details in the data
      r.error = true;
      id &= ~0x20000000u;
    }
    if (id > 0x1FFFFFFFu) return fail(why, at(f0) + (r.error ? "error frame ID with bits over 0x3FFFFFFF" : "extended CAN ID over 0x1FFFFFFF"));
  } else if (id > 0x7FF) {
    return fail(why, at(f0) + "standard CAN ID over 0x7FF");
  }
  r.id = id;
  size_t q = hash + 1;
  if (q < fr.size() && fr[q] == '#') {  // CAN FD: ## then the flags nibble, then up to 64 bytes
    if (r.error) return fail(why, at(f0 + q) + "an error frame cannot be a CAN FD frame");
    r.fd = true;
    ++q;
    const int flags = q < fr.size() ? hexval(fr[q]) : -1;
    if (flags < 0) return fail(why, at(f0 + q) + "CAN FD frame: expected the flags hex digit after ##");
    r.fd_flags = static_cast<uint8_t>(flags);
    ++q;
  }
  if (!r.fd && q < fr.size() && (fr[q] == 'R' || fr[q] == 'r')) {
    r.remote = true;
    ++q;
    if (q < fr.size()) {
      const int v = hexval(fr[q]);
      if (v < 0 || v > 8 || q + 1 != fr.size()) return fail(why, at(f0 + q) + "remote frame: expected R or R0..R8");
      r.dlc = static_cast<uint8_t>(v);
    }
    out = r;
    return true;
  }
  uint8_t dlc = 0;
  while (q < fr.size()) {
    if (fr[q] == '.') { ++q; continue; }
    if (dlc >= (r.fd ? 64 : 8)) return fail(why, at(f0 + q) + (r.fd ? "more than 64 data bytes" : "more than 8 data bytes"));
    if (q + 1 >= fr.size()) return fail(why, at(f0 + q) + "odd number of hex digits in the data");
    const int hi = hexval(fr[q]), lo = hexval(fr[q + 1]);
    if (hi < 0 || lo < 0) return fail(why, at(f0 + q) + "data has a non-hex character");
    r.data[dlc++] = static_cast<uint8_t>((hi << 4) | lo);
    q += 2;
  }
  r.dlc = dlc;
  out = r;
  return true;
}

std::vector<CanLogRecord> read_candump_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open candump log: ") + std::strerror(errno));
  std::vector<CanLogRecord> out;
  std::string line;
  size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    CanLogRecord r;
    std::string why;
    if (!parse_candump_line(line, r, &why))
      throw InputError(path + ":" + std::to_string(lineno), why + " (candump log line: \"(SECONDS.USEC) IFACE III#DATA\")");
    out.push_back(std::move(r));
  }
  if (in.bad()) throw InputError(path, "read error");
  return out;
}

CandumpWriter::CandumpWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw InputError(path, std::string("cannot write candump log: ") + std::strerror(errno));
}

CandumpWriter::~CandumpWriter() {
  if (file_) std::fclose(file_);
}

void CandumpWriter::write(const CanLogRecord& r) {
  const std::string line = format_candump_line(r) + "\n";
  std::fwrite(line.data(), 1, line.size(), file_);
  std::fflush(file_);
  ++lines_;
}

}  // namespace softgrasp
