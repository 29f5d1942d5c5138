// Tests for can/can_log: candump log lines written exactly as can-utils writes them, read back
// identical, every kind of bad line rejected with its reason and line number, and interop with
// the real can-utils (Debian's can-utils: log2asc must convert our log, and what asc2log makes
// of that must read back as the same frames at the same relative times).
#include "sg_test.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "can_test_support.hpp"
#include "softgrasp/can/can_log.hpp"
#include "softgrasp/common/error.hpp"

using namespace softgrasp;

namespace {

CanLogRecord rec(int64_t t_us, const char* iface, uint32_t id, std::vector<uint8_t> data, bool ext = false, bool rtr = false) {
  CanLogRecord r;
  r.time_us = t_us;
  r.iface = iface;
  r.id = id;
  r.extended = ext;
  r.remote = rtr;
  r.dlc = static_cast<uint8_t>(data.size());
  for (size_t i = 0; i < data.size() && !rtr; ++i) r.data[i] = data[i];
  return r;
}

std::string tmp_path(const char* name) {
  static cantest::TempDir dir;  // removed with its files when the suite exits
  return dir.path + "/" + name;
}

// Runs a shell command, returns its stdout; *status = exit status (-1 when it did not exit).
std::string run(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) { *status = -1; return out; }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

bool have(const char* tool) {
  int st = 0;
  run(std::string("command -v ") + tool + " >/dev/null 2>&1", &st);
  return st == 0;
}

std::vector<CanLogRecord> sample_log() {
  return {rec(1436509052249713, "can0", 0x123, {0xDE, 0xAD, 0xBE, 0xEF}),
          rec(1436509052250000, "can0", 0x181, {0x01, 0x02, 0x00, 0x00}),
          rec(1436509052260001, "can0", 0x7FF, {}),
          rec(1436509052270002, "can0", 0x100, {1, 2, 3, 4, 5, 6, 7, 8}),
          rec(1436509052280003, "can0", 0x100, {0, 0, 0, 0}, false, true),
          rec(1436509052290004, "can0", 0x12345678, {0xAA}, true)};
}

void write_lines(const std::string& path, const std::vector<CanLogRecord>& rs) {
  CandumpWriter w(path);
  for (const auto& r : rs) w.write(r);
}

}  // namespace

static void formats_lines_as_candump_does(void** /*state*/) {
  // Expected strings typed from can-utils' candump.c/lib.c formats: "(%010ld.%06ld) %s %03X#%02X.."
  assert_string_equal(format_candump_line(rec(1436509052249713, "can0", 0x123, {0xDE, 0xAD, 0xBE, 0xEF})).c_str(),
                      "(1436509052.249713) can0 123#DEADBEEF");
  assert_string_equal(format_candump_line(rec(1000002, "hand", 0x0A, {0x0F})).c_str(), "(0000000001.000002) hand 00A#0F");
  assert_string_equal(format_candump_line(rec(0, "can0", 0x7FF, {})).c_str(), "(0000000000.000000) can0 7FF#");
  assert_string_equal(format_candump_line(rec(0, "can0", 0x100, {}, false, true)).c_str(), "(0000000000.000000) can0 100#R");
  assert_string_equal(format_candump_line(rec(0, "can0", 0x100, {0, 0, 0, 0}, false, true)).c_str(), "(0000000000.000000) can0 100#R4");
  assert_string_equal(format_candump_line(rec(0, "can1", 0x1ABCDEF0, {0x01, 0x23}, true)).c_str(), "(0000000000.000000) can1 1ABCDEF0#0123");
  CanFrame f{};
  f.id = SG_ID_HOST_HB;
  f.dlc = 2;
  f.data[0] = 0x2A;
  assert_string_equal(format_candump_line(make_log_record(1436509052000000, "sim", f)).c_str(), "(1436509052.000000) sim 101#2A00");
}

static void random_records_round_trip(void** /*state*/) {
  std::mt19937 g(42);
  for (int k = 0; k < 2000; ++k) {
    const bool ext = g() % 4 == 0, rtr = g() % 8 == 0;
    const uint32_t id = ext ? g() & 0x1FFFFFFFu : g() & 0x7FFu;
    std::vector<uint8_t> d(g() % 9);
    for (auto& b : d) b = static_cast<uint8_t>(g());
    const CanLogRecord r = rec(static_cast<int64_t>(g()) * 1000 + g() % 1000000, k % 2 ? "can0" : "vcan12", id, d, ext, rtr);
    const std::string line = format_candump_line(r);
    CanLogRecord back;
    std::string why;
    SG_ASSERT_TRUE_MSG(parse_candump_line(line, back, &why), "%s: %s", line.c_str(), why.c_str());
    SG_ASSERT_TRUE_MSG(back == r, "round trip changed %s into %s", line.c_str(), format_candump_line(back).c_str());
  }
}

static void reads_what_can_utils_accepts(void** /*state*/) {
  CanLogRecord r;
  std::string why;
  // lower case, '.' separators (lib.c parse_canframe), padded interface (candump's %*s), the
  // direction flag that asc2log and candump -x append, a trailing CR.
  assert_true(parse_candump_line("(1436509052.249713)   can0 123#de.ad.BE.ef R\r\n", r, &why));
  assert_int_equal(r.time_us, 1436509052249713LL);
  assert_string_equal(r.iface.c_str(), "can0");
  assert_int_equal(r.id, 0x123);
  assert_int_equal(r.dlc, 4);
  assert_int_equal(r.data[0], 0xDE);
  assert_int_equal(r.data[3], 0xEF);
  assert_true(parse_candump_line("(1.000000) can0 123#R T", r, &why));
  assert_true(r.remote);
  assert_int_equal(r.dlc, 0);
  assert_true(parse_candump_line("(1.000000) can0 00000123#R8", r, &why));
  assert_true(r.remote && r.extended);
  assert_int_equal(r.dlc, 8);
  CanFrame f;
  assert_false(log_record_to_frame(r, f));  // remote + extended: not a CanFrame
  assert_true(parse_candump_line("(1.000000) can0 181#01020304", r, &why));
  assert_true(log_record_to_frame(r, f));
  assert_int_equal(f.id, 0x181);
  assert_int_equal(f.dlc, 4);
  assert_int_equal(f.data[3], 4);
}

static void rejects_bad_lines_with_a_reason(void** /*state*/) {
  struct Case {
    const char* line;
    const char* why;  // a piece of the expected reason
  } cases[] = {
      {"", "expected '('"},
      {"1436509052.249713 can0 123#00", "expected '('"},
      {"(1436509052) can0 123#00", "SECONDS.MICROSECONDS"},
      {"(1436509052.2497) can0 123#00", "6 digits"},
      {"(1436509052.249713 can0 123#00", "closing the timestamp"},
      {"(1436509052.249713)can0 123#00", "space before the interface"},
      {"(1436509052.249713) can0", "after the interface"},
      {"(1436509052.249713) can0 12300", "no '#'"},
      {"(1436509052.249713) can0 12#00", "3 hex digits"},
      {"(1436509052.249713) can0 1234#00", "3 hex digits"},
      {"(1436509052.249713) can0 12G#00", "non-hex"},
      {"(1436509052.249713) can0 800#00", "over 0x7FF"},
      {"(1436509052.249713) can0 40000001#00", "over 0x1FFFFFFF"},
      {"(1436509052.249713) can0 60000001#00", "over 0x3FFFFFFF"},
      {"(1436509052.249713) can0 123##", "flags hex digit"},
      {"(1436509052.249713) can0 20000004##100", "cannot be a CAN FD"},
      {"(1436509052.249713) can0 123#0", "odd number"},
      {"(1436509052.249713) can0 123#0X", "non-hex"},
      {"(1436509052.249713) can0 123#000102030405060708", "more than 8"},
      {"(1436509052.249713) can0 123##1DEA", "odd number"},
      {"(1436509052.249713) can0 123#R9", "R0..R8"},
      {"(1436509052.249713) can0 123#00 extra", "unexpected text"},
  };
  for (const Case& c : cases) {
    CanLogRecord r;
    std::string why;
    SG_ASSERT_TRUE_MSG(!parse_candump_line(c.line, r, &why), "accepted bad line \"%s\"", c.line);
    SG_ASSERT_TRUE_MSG(why.find(c.why) != std::string::npos, "\"%s\": reason \"%s\" lacks \"%s\"", c.line, why.c_str(), c.why);
  }
}

// candump -e logs: error frames (CAN_ERR_FLAG in an 8-digit ID) and CAN FD frames (##) are
// read, marked, kept out of CanFrame, and written back as they were.
static void reads_error_and_fd_frames(void** /*state*/) {
  CanLogRecord r;
  std::string why;
  CanFrame f;
  assert_true(parse_candump_line("(1.000000) can0 20000004#0004000000000000", r, &why));
  assert_true(r.error);
  assert_int_equal(r.id, 0x4);  // CAN_ERR_CRTL, without the flag
  assert_int_equal(r.dlc, 8);
  assert_int_equal(r.data[1], 0x04);
  assert_false(log_record_to_frame(r, f));
  assert_string_equal(format_candump_line(r).c_str(), "(0000000001.000000) can0 20000004#0004000000000000");
  const std::string fd = "(0000000002.500000) can1 123##1" + std::string(2 * 64, 'A');
  SG_ASSERT_TRUE_MSG(parse_candump_line(fd, r, &why), "%s", why.c_str());
  assert_true(r.fd && !r.error && !r.extended);
  assert_int_equal(r.fd_flags, 1);
  assert_int_equal(r.dlc, 64);
  assert_int_equal(r.data[63], 0xAA);
  assert_false(log_record_to_frame(r, f));
  assert_string_equal(format_candump_line(r).c_str(), fd.c_str());
  assert_false(parse_candump_line(fd + "AA", r, &why));
  SG_ASSERT_TRUE_MSG(why.find("more than 64") != std::string::npos, "%s", why.c_str());
  CanLogRecord back;
  assert_true(parse_candump_line("(1.000000) can0 12345678##3", r, &why));  // extended FD, no data
  assert_true(r.fd && r.extended && r.dlc == 0 && r.fd_flags == 3);
  assert_true(parse_candump_line(format_candump_line(r), back, &why));
  assert_true(back == r);
}

static void a_bad_file_names_its_line(void** /*state*/) {
  const std::string p = tmp_path("bad.log");
  {
    std::ofstream o(p);
    o << "(1.000000) can0 123#00\n\n(1.000001) can0 124#01\n(1.000002) can0 12X#00\n";
  }
  try {
    read_candump_log(p);
    fail_msg("bad log accepted");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == p + ":4", "field %s", e.field().c_str());
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("non-hex") != std::string::npos, "%s", e.what());
  }
  try {
    read_candump_log(tmp_path("missing.log"));
    fail_msg("missing log accepted");
  } catch (const InputError& e) {
    assert_true(std::string(e.what()).find("cannot open") != std::string::npos);
  }
}

static void written_log_reads_back_identical(void** /*state*/) {
  const std::string p = tmp_path("round.log");
  const auto rs = sample_log();
  write_lines(p, rs);
  const auto back = read_candump_log(p);
  assert_int_equal(back.size(), rs.size());
  for (size_t i = 0; i < rs.size(); ++i) SG_ASSERT_TRUE_MSG(back[i] == rs[i], "record %zu differs", i);
}

static void log2asc_converts_our_log(void** /*state*/) {
  if (!have("log2asc")) {
    print_message("skipped: log2asc (Debian package can-utils) is not installed\n");
    skip();
  }
  const std::string p = tmp_path("interop.log");
  const auto rs = sample_log();
  write_lines(p, rs);
  int st = -1;
  const std::string asc = run("log2asc -I " + p + " can0 2>&1", &st);
  assert_int_equal(st, 0);
  // ASC event lines: "<t> <channel> <id>[x] Rx d <dlc> <bytes..>" or "... Rx r [dlc]";
  // t relative to the first frame in s.
  std::istringstream in(asc);
  std::string line;
  size_t k = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double t = 0;
    std::string ch, id, dir, kind;
    if (!(ls >> t >> ch >> id >> dir >> kind) || dir != "Rx") continue;  // header lines
    assert_true(k < rs.size());
    const CanLogRecord& r = rs[k];
    SG_ASSERT_NEAR(t, (r.time_us - rs[0].time_us) * 1e-6, 0.5e-6);
    assert_string_equal(ch.c_str(), "1");
    char want_id[16];
    std::snprintf(want_id, sizeof want_id, r.extended ? "%Xx" : "%X", r.id);
    assert_string_equal(id.c_str(), want_id);
    if (r.remote) {
      assert_string_equal(kind.c_str(), "r");
    } else {
      assert_string_equal(kind.c_str(), "d");
      unsigned dlc = 99;
      ls >> dlc;
      assert_int_equal(dlc, r.dlc);
      for (unsigned i = 0; i < r.dlc; ++i) {
        unsigned b = 999;
        ls >> std::hex >> b;
        assert_int_equal(b, r.data[i]);
      }
    }
    ++k;
  }
  SG_ASSERT_TRUE_MSG(k == rs.size(), "log2asc printed %zu of %zu frames:\n%s", k, rs.size(), asc.c_str());
}

static void asc2log_output_reads_back(void** /*state*/) {
  if (!have("log2asc") || !have("asc2log")) {
    print_message("skipped: log2asc/asc2log (Debian package can-utils) are not installed\n");
    skip();
  }
  const std::string p = tmp_path("there.log"), a = tmp_path("there.asc"), b = tmp_path("back.log");
  const auto rs = sample_log();
  write_lines(p, rs);
  int st = -1;
  run("log2asc -I " + p + " -O " + a + " can0 2>&1", &st);
  assert_int_equal(st, 0);
  run("asc2log -I " + a + " -O " + b + " 2>/dev/null", &st);
  assert_int_equal(st, 0);
  const auto back = read_candump_log(b);  // asc2log appends " R": must be accepted
  assert_int_equal(back.size(), rs.size());
  for (size_t i = 0; i < rs.size(); ++i) {
    // asc2log restamps from "now": compare times relative to the first frame.
    SG_ASSERT_NEAR(static_cast<double>(back[i].time_us - back[0].time_us), static_cast<double>(rs[i].time_us - rs[0].time_us), 1.0);
    CanLogRecord want = rs[i];
    want.time_us = back[i].time_us;
    SG_ASSERT_TRUE_MSG(back[i] == want, "frame %zu: %s came back as %s", i, format_candump_line(rs[i]).c_str(),
                       format_candump_line(back[i]).c_str());
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(formats_lines_as_candump_does),
      cmocka_unit_test(random_records_round_trip),
      cmocka_unit_test(reads_what_can_utils_accepts),
      cmocka_unit_test(rejects_bad_lines_with_a_reason),
      cmocka_unit_test(reads_error_and_fd_frames),
      cmocka_unit_test(a_bad_file_names_its_line),
      cmocka_unit_test(written_log_reads_back_identical),
      cmocka_unit_test(log2asc_converts_our_log),
      cmocka_unit_test(asc2log_output_reads_back),
  };
  return cmocka_run_group_tests_name("can/can_log", tests, nullptr, nullptr);
}
