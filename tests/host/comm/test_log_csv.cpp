// log_csv: an LCM log written here through LCM's file:// provider (the same event-log format
// lcm-logger writes) with known messages is decoded into one CSV per channel; every number is
// read back from the CSV text and compared with what was published; a log with events of an
// unknown type, truncated messages and a channel that changes type is decoded all the same,
// those events counted; a file that is not a log is refused; --plot draws two PNGs.
#include "sg_test.hpp"

#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/plant_state_t.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/log_csv.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/fingertip_wrench_t.hpp"
#include "softgrasp/grasp_plan_t.hpp"
#include "softgrasp/hand_state_t.hpp"
#include "softgrasp/hand_status_t.hpp"

using namespace softgrasp;

static std::string scratch() {
  static std::string dir;
  if (dir.empty()) {
    char t[] = "/tmp/softgrasp-logcsv-XXXXXX";
    dir = mkdtemp(t);
  }
  return dir;
}

// A CSV as a header and rows of cells (quoted cells keep their commas).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    fail_msg("no column %s", name.c_str());
    return 0;
  }
  double num(size_t row, const std::string& name) const { return std::stod(rows.at(row).at(col(name))); }
};

static std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  bool q = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"') {
      if (q && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
      else q = !q;
    } else if (c == ',' && !q) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

static Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  assert_true(in.good());
  Csv c;
  std::string line;
  std::getline(in, line);
  c.header = split(line);
  while (std::getline(in, line)) {
    c.rows.push_back(split(line));
    assert_int_equal(c.rows.back().size(), c.header.size());
  }
  return c;
}

static void a_log_becomes_one_csv_per_channel_with_its_numbers(void** state) {
  (void)state;
  const std::string log = scratch() + "/run.lcmlog";
  {
    lcm::LCM out("file://" + log + "?mode=w");
    assert_true(out.good());
    for (int i = 0; i < 5; ++i) {
      hand_state_t s{};
      s.utime = 1000 + i;
      s.mode = static_cast<int8_t>(i % 5);
      s.fingers_valid = 7;
      for (int f = 0; f < 3; ++f)
        for (int j = 0; j < 3; ++j) {
          s.q_rad[f][j] = 0.1 * i + 0.01 * f + 0.001 * j;
          s.p_tip_m[f][j] = -0.5 * s.q_rad[f][j];
        }
      s.in_contact[2] = i >= 3;
      out.publish(channels::kHandState, &s);
      fingertip_wrench_t w{};
      w.utime = 2000 + i;
      w.fingers_valid = 7;
      for (int f = 0; f < 3; ++f) {
        w.normal_force_N[f] = 2.5 * i + f;
        for (int a = 0; a < 3; ++a) w.force_N[f][a] = i - a + 0.125 * f;
      }
      out.publish(channels::kWrench, &w);
    }
    hand_status_t st{};
    st.utime = 7;
    st.mode = 2;
    st.text = "GRASP (from APPROACH: host request), faults none";
    out.publish(channels::kHandStatus, &st);
    grasp_plan_t p{};
    p.format = "softgrasp-plan/1";
    p.num_contacts = 2;
    p.contacts.resize(2);
    p.contacts[1].planned_normal_force_N = 2.618;
    p.contacts[1].penetration_setpoint_m = 0.000871;
    p.quality = std::nan("");
    out.publish(channels::kPlan, &p);
  }
  const std::string dir = scratch() + "/csv";
  const comm::LogCsvResult r = comm::log_to_csv(log, dir);
  assert_int_equal(r.events, 12);
  assert_int_equal(r.unknown_type, 0);
  assert_int_equal(r.malformed, 0);
  assert_int_equal(r.channels.size(), 4);
  assert_string_equal(r.channels.at(channels::kHandState).type.c_str(), "hand_state_t");
  const Csv s = read_csv(dir + "/SOFTGRASP_HAND_STATE.csv");
  assert_int_equal(s.rows.size(), 5);
  assert_string_equal(s.header[0].c_str(), "t_s");
  for (size_t i = 0; i < 5; ++i) {
    SG_ASSERT_NEAR(s.num(i, "utime"), 1000 + i, 0);
    SG_ASSERT_NEAR(s.num(i, "q_rad_1_2"), 0.1 * i + 0.01 + 0.002, 1e-12);
    SG_ASSERT_NEAR(s.num(i, "p_tip_m_2_0"), -0.5 * (0.1 * i + 0.02), 1e-12);
    SG_ASSERT_NEAR(s.num(i, "in_contact_2"), i >= 3 ? 1 : 0, 0);
    SG_ASSERT_NEAR(s.num(i, "mode"), i % 5, 0);
    assert_true(s.num(i, "t_s") >= 0 && (i == 0 || s.num(i, "t_s") >= s.num(i - 1, "t_s")));
  }
  const Csv w = read_csv(dir + "/SOFTGRASP_WRENCH.csv");
  assert_int_equal(w.rows.size(), 5);
  SG_ASSERT_NEAR(w.num(4, "normal_force_N_2"), 12.0, 1e-12);
  SG_ASSERT_NEAR(w.num(3, "force_N_1_2"), 3 - 2 + 0.125, 1e-12);
  const Csv st = read_csv(dir + "/SOFTGRASP_HAND_STATUS.csv");
  assert_string_equal(st.rows[0][st.col("text")].c_str(), "GRASP (from APPROACH: host request), faults none");
  const Csv p = read_csv(dir + "/SOFTGRASP_PLAN.csv");
  assert_int_equal(p.rows.size(), 2);  // one row per contact
  SG_ASSERT_NEAR(p.num(1, "planned_normal_force_N"), 2.618, 1e-12);
  SG_ASSERT_NEAR(p.num(1, "contact"), 1, 0);
  assert_string_equal(p.rows[0][p.col("quality")].c_str(), "nan");
  // The plots: two PNGs (a PNG starts with \x89PNG).
  const std::vector<std::string> pngs = comm::plot_log_csv(r, dir);
  assert_int_equal(pngs.size(), 2);
  for (const std::string& png : pngs) {
    std::ifstream in(png, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    assert_true(magic[1] == 'P' && magic[2] == 'N' && magic[3] == 'G');
  }
}

static void bad_events_are_counted_and_the_rest_decoded(void** state) {
  (void)state;
  const std::string log = scratch() + "/bad.lcmlog";
  {
    lcm::LCM out("file://" + log + "?mode=w");
    fingertip_wrench_t w{};
    w.normal_force_N[0] = 1.5;
    std::vector<uint8_t> b(static_cast<size_t>(w.getEncodedSize()));
    w.encode(b.data(), 0, static_cast<int>(b.size()));
    out.publish(channels::kWrench, &w);
    out.publish(channels::kWrench, b.data(), static_cast<unsigned>(b.size() - 4));  // truncated
    const char junk[] = "not an lcm message at all";
    out.publish("OTHER", junk, sizeof junk);                                         // unknown type
    hand_state_t s{};
    out.publish(channels::kWrench, &s);                                              // type changes
    out.publish(channels::kWrench, &w);
  }
  const comm::LogCsvResult r = comm::log_to_csv(log, scratch() + "/bad");
  assert_int_equal(r.events, 5);
  assert_int_equal(r.unknown_type, 1);
  assert_int_equal(r.malformed, 2);
  assert_int_equal(r.channels.at(channels::kWrench).rows, 2);
  assert_int_equal(r.channels.count("OTHER"), 0);
  bool named = false;
  for (const std::string& n : r.notes) named = named || n.find("truncated") != std::string::npos;
  assert_true(named);
}

// The columns come from the .lcm files (tools/lcm_csv_gen.py), so a new message needs no
// hand-written list: plant_state_t and a nested hand_setpoints_t, column counts by hand from
// the declarations (t_s + every scalar + every array element).
static void every_field_of_the_lcm_files_becomes_a_column(void** state) {
  (void)state;
  const std::string log = scratch() + "/plant.lcmlog";
  {
    lcm::LCM out("file://" + log + "?mode=w");
    plant_state_t ps{};
    ps.utime = 5;
    ps.servo_error[2][1] = 32;
    ps.normal_force_N[2] = 2.75;
    ps.contact_slipping[1] = 1;
    out.publish(channels::kPlantState, &ps);
    hand_setpoints_t sp{};
    sp.finger[2].p_HC_m[0] = 0.0625;
    sp.finger[1].target_is_force = 1;
    out.publish(channels::kSetpoints, &sp);
  }
  const std::string dir = scratch() + "/plantcsv";
  const comm::LogCsvResult r = comm::log_to_csv(log, dir);
  assert_int_equal(r.channels.size(), 2);
  const Csv ps = read_csv(dir + "/SOFTGRASP_PLANT_STATE.csv");
  // plant_state_t: utime, t_s, p[3], q[4], disp[3], rot, fixture, load[6], 6 x [3] per finger,
  // damage, q_rad[3][3], servo_error[3][3], ft_silent[3]; plus the log's t_s column.
  const size_t fields = 1 + 1 + 3 + 4 + 3 + 1 + 1 + 6 + 6 * 3 + 1 + 9 + 9 + 3;
  assert_int_equal(ps.header.size(), 1 + fields);
  SG_ASSERT_NEAR(ps.num(0, "servo_error_2_1"), 32, 0);
  SG_ASSERT_NEAR(ps.num(0, "normal_force_N_2"), 2.75, 0);
  SG_ASSERT_NEAR(ps.num(0, "contact_slipping_1"), 1, 0);
  const Csv sp = read_csv(dir + "/SOFTGRASP_SETPOINTS.csv");
  // utime, seq, finger_mask, then per finger p_HC_m[3], n_H[3], target_is_force, target.
  assert_int_equal(sp.header.size(), 1 + 3 + 3 * 8);
  SG_ASSERT_NEAR(sp.num(0, "p_HC_m_2_0"), 0.0625, 0);
  SG_ASSERT_NEAR(sp.num(0, "target_is_force_1"), 1, 0);
}

static void a_file_that_is_not_a_log_is_refused(void** state) {
  (void)state;
  const std::string p = scratch() + "/notalog.txt";
  std::ofstream(p) << "hello, this is text\n";
  auto read = [](const std::string& path) { return comm::log_to_csv(path, scratch() + "/x"); };
  try {
    read(p);
    fail_msg("accepted a text file");
  } catch (const InputError& e) {
    assert_true(std::string(e.what()).find("notalog.txt") != std::string::npos);
  }
  try {
    read(scratch() + "/missing.lcmlog");
    fail_msg("accepted a missing file");
  } catch (const InputError& e) {
    assert_true(std::string(e.what()).find("no such file") != std::string::npos);
  }
  struct stat sb{};
  assert_true(stat((scratch() + "/x").c_str(), &sb) != 0);  // nothing written
}

// lcm-logger's logs start with whatever came first (a self-test message ~1 s early): t_s counts
// from each channel's own first event unless --t0 says otherwise; doubles keep every bit; the
// index column of a per-contact CSV comes right after t_s. Timestamps are written by hand
// (lcm::LogFile), so every expected time is exact.
static void time_origin_precision_and_index_column(void** state) {
  (void)state;
  const std::string log = scratch() + "/origin.lcmlog";
  const int64_t t_self = 1766389200000000LL, t_w0 = t_self + 1000000, t_w1 = t_self + 1250000;
  const double third = 1.0 / 3.0, tiny = 0.1 + 0.2;  // 0.30000000000000004: 17 digits needed
  {
    lcm::LogFile f(log, "w");
    assert_true(f.good());
    auto write = [&f](int64_t t, const std::string& ch, auto& msg) {
      std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
      msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent ev;
      ev.eventnum = 0;
      ev.timestamp = t;
      ev.channel = ch;
      ev.datalen = static_cast<int32_t>(buf.size());
      ev.data = buf.data();
      assert_int_equal(f.writeEvent(&ev), 0);
    };
    hand_status_t st{};
    st.text = "self-test";
    write(t_self, "SELFTEST", st);
    fingertip_wrench_t w{};
    w.normal_force_N[0] = third;
    w.normal_force_N[1] = tiny;
    write(t_w0, channels::kWrench, w);
    write(t_w1, channels::kWrench, w);
    grasp_plan_t p{};
    p.num_contacts = 2;
    p.contacts.resize(2);
    write(t_w1, channels::kPlan, p);
  }
  const std::string wcsv = scratch() + "/origin/" + std::string(channels::kWrench) + ".csv";
  comm::log_to_csv(log, scratch() + "/origin");
  Csv c = read_csv(wcsv);
  assert_string_equal(c.rows[0][0].c_str(), "0");     // the channel's first event, not the self-test
  assert_string_equal(c.rows[1][0].c_str(), "0.25");  // exact in binary, so printed short
  assert_true(c.num(0, "normal_force_N_0") == third);  // bit-identical after the text round trip
  assert_true(c.num(0, "normal_force_N_1") == tiny);
  assert_string_equal(c.rows[0][c.col("normal_force_N_1")].c_str(), "0.30000000000000004");
  comm::LogCsvOptions o;
  o.origin = comm::LogCsvOptions::Origin::kLog;
  comm::log_to_csv(log, scratch() + "/origin", o);
  c = read_csv(wcsv);
  assert_string_equal(c.rows[0][0].c_str(), "1");
  assert_string_equal(c.rows[1][0].c_str(), "1.25");
  o.origin = comm::LogCsvOptions::Origin::kGiven;
  o.t0_us = t_self + 500000;
  comm::log_to_csv(log, scratch() + "/origin", o);
  c = read_csv(wcsv);
  assert_string_equal(c.rows[0][0].c_str(), "0.5");
  const Csv plan = read_csv(scratch() + "/origin/" + std::string(channels::kPlan) + ".csv");
  assert_string_equal(plan.header[0].c_str(), "t_s");
  assert_string_equal(plan.header[1].c_str(), "contact");  // time, index, then the values
  assert_string_equal(plan.rows[1][1].c_str(), "1");
}

// Issue 18 item 8: a finger whose force did not arrive (fingers_valid bit clear, the bridge's
// 0 N placeholder) is a gap in the plot, not a drop to 0 N. Six cycles, finger 1 missing in
// cycles 2 and 3: its four force lines (normal, x, y, z) are each broken once (an SVG path with
// two move-tos); every other line of the figure is one stroke.
static std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

static void a_finger_marked_invalid_is_a_gap_in_the_plot(void** state) {
  (void)state;
  const std::string log = scratch() + "/mask.lcmlog";
  {
    lcm::LCM out("file://" + log + "?mode=w");
    for (int i = 0; i < 6; ++i) {
      fingertip_wrench_t w{};
      w.utime = 1000 + 10000 * i;
      const bool f1 = i != 2 && i != 3;
      w.fingers_valid = static_cast<int8_t>(0x5 | (f1 ? 0x2 : 0));
      for (int f = 0; f < 3; ++f) {
        const bool valid = f != 1 || f1;
        w.normal_force_N[f] = valid ? 5.0 + 0.1 * i : 0.0;
        for (int j = 0; j < 3; ++j) w.force_N[f][j] = valid ? 1.0 + j + 0.1 * i : 0.0;
      }
      out.publish(channels::kWrench, &w);
    }
  }
  const std::string dir = scratch() + "/mask";
  const comm::LogCsvResult r = comm::log_to_csv(log, dir);
  const std::vector<std::string> svgs = comm::plot_log_csv(r, dir, "svg");
  assert_int_equal(svgs.size(), 1);
  const std::string svg = slurp(svgs[0]);
  int broken = 0, strokes = 0;
  for (size_t at = svg.find("<path d=\""); at != std::string::npos; at = svg.find("<path d=\"", at + 1)) {
    const size_t end = svg.find('"', at + 9);
    const std::string d = svg.substr(at + 9, end - at - 9);
    const long moves = std::count(d.begin(), d.end(), 'M');
    ++strokes;
    if (moves >= 2) ++broken;
  }
  assert_true(strokes > 20);
  assert_int_equal(broken, 4);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(time_origin_precision_and_index_column),
      cmocka_unit_test(a_log_becomes_one_csv_per_channel_with_its_numbers),
      cmocka_unit_test(bad_events_are_counted_and_the_rest_decoded),
      cmocka_unit_test(every_field_of_the_lcm_files_becomes_a_column),
      cmocka_unit_test(a_file_that_is_not_a_log_is_refused),
      cmocka_unit_test(a_finger_marked_invalid_is_a_gap_in_the_plot),
  };
  const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
  if (failed == 0) std::system(("rm -rf '" + scratch() + "'").c_str());  // kept for a look when something failed
  return failed;
}
