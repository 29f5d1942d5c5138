// The HIL report's readers and writers (host/softgrasp/hil/report.hpp, chain.hpp): failsafe times
// and bus load from hand-written candump logs (numbers by hand), the plant report's timing
// figures, the LCM log's event and transition counts from a log written here, the CSV and the
// plots, the table's last line.
#include "sg_test.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <lcm/lcm-cpp.hpp>

#include "softgrasp/can/can_log.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/hand_status_t.hpp"
#include "softgrasp/hil/chain.hpp"
#include "softgrasp/hil/report.hpp"
#include "softgrasp/load_test_event_t.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
}

using namespace softgrasp;
using namespace softgrasp::hil;

static std::string scratch() {
  static std::string dir;
  if (dir.empty()) {
    char t[] = "/tmp/softgrasp-hil-report-XXXXXX";
    dir = mkdtemp(t);
  }
  return dir;
}

static std::string line_of(int64_t t_us, const CanFrame& f) { return format_candump_line(make_log_record(t_us, "hil", f)) + "\n"; }

static CanFrame status_frame(int mode, int prev, int reason, int counter) {
  sg_msg_status_t m{};
  m.mode = static_cast<uint8_t>(mode);
  m.prev_mode = static_cast<uint8_t>(prev);
  m.reason = static_cast<uint8_t>(reason);
  m.counter = static_cast<uint8_t>(counter);
  m.ready = 7;
  CanFrame f{};
  sg_pack_status(&m, &f);
  return f;
}

// COMMAND every 10 ms up to t = 1.200 s, then none; STATUS HOLD (setpoint stale) at 1.3012 s and
// RELEASE (stale release) at 2.2008 s: 101.2 ms and 1000.8 ms after the last COMMAND.
static void failsafe_times_are_read_from_the_bus_log(void** state) {
  (void)state;
  const std::string p = scratch() + "/stale.log";
  std::ofstream o(p);
  const int64_t t0 = 1700000000000000;
  CanFrame cmd{};
  cmd.id = SG_ID_COMMAND;
  cmd.dlc = SG_DLC_COMMAND;
  for (int i = 0; i <= 20; ++i) {
    o << line_of(t0 + 1000000 + i * 10000, cmd);
    o << line_of(t0 + 1000000 + i * 10000 + 300, status_frame(SG_MODE_GRASP, SG_MODE_GRASP, SG_REASON_PERIODIC, 3));
  }
  o << line_of(t0 + 1301200, status_frame(SG_MODE_HOLD, SG_MODE_GRASP, SG_REASON_SETPOINT_STALE, 4));
  o << line_of(t0 + 1800000, status_frame(SG_MODE_HOLD, SG_MODE_HOLD, SG_REASON_PERIODIC, 4));
  o << line_of(t0 + 2200800, status_frame(SG_MODE_RELEASE, SG_MODE_HOLD, SG_REASON_STALE_RELEASE, 5));
  o << line_of(t0 + 2700900, cmd);  // the host back afterwards: not the last one before HOLD
  o.close();
  double hold = 0, rel = 0;
  stale_times_from_candump(p, hold, rel);
  SG_ASSERT_NEAR(hold, 101.2, 1e-9);
  SG_ASSERT_NEAR(rel, 1000.8, 1e-9);
  stale_times_from_candump(scratch() + "/missing.log", hold, rel);
  SG_ASSERT_NEAR(hold, -1, 0);
  SG_ASSERT_NEAR(rel, -1, 0);
}

// 1000 frames of 8 bytes in the first second (135 bits each: 47 + 64 + (33 + 64) / 4), 500 of
// 0 bytes in the second (55 bits: 47 + 33 / 4), one at 2.5 s (window incomplete, not counted):
// 13.5 % and 2.75 % of 1 Mbit/s, mean 8.125 %.
static void bus_load_is_counted_per_second_from_the_bus_log(void** state) {
  (void)state;
  const std::string p = scratch() + "/load.log";
  std::ofstream o(p);
  const int64_t t0 = 1700000000000000;
  CanFrame f8{}, f0{};
  f8.id = 0x198;
  f8.dlc = 8;
  f0.id = 0x10;
  f0.dlc = 0;
  for (int i = 0; i < 1000; ++i) o << line_of(t0 + i * 1000, f8);
  for (int i = 0; i < 500; ++i) o << line_of(t0 + 1000000 + i * 2000, f0);
  o << line_of(t0 + 2500000, f8);
  o.close();
  double mean = 0, max = 0;
  bus_load_from_candump(p, mean, max);
  SG_ASSERT_NEAR(max, 13.5, 1e-9);
  SG_ASSERT_NEAR(mean, 8.125, 1e-9);
}

static void the_plant_report_gives_the_timing_figures(void** state) {
  (void)state;
  const nlohmann::json r = nlohmann::json::parse(R"({"format": "softgrasp-plant-report/1",
    "timing": {"latency_us": {"count": 812, "median": 640, "p1": 300, "p99": 1830, "max": 2500, "mean": 700, "messages": 300},
               "loop_period_us": {"all": {"count": 9000, "median": 1000, "p1": 940, "p99": 1065, "max": 2100, "mean": 1000, "jitter": 125},
                                  "per_bus": []},
               "can_bus_load": {"mean_percent": 38.7, "max_percent": 40.2, "windows": 9}},
    "contacts": [{"peak_pressure_Pa": 1.2e5}]})");
  const Timing t = timing_from_plant_report(r);
  assert_true(t.have_latency && t.have_loop && t.have_bus);
  SG_ASSERT_NEAR(t.latency_median_us, 640, 0);
  SG_ASSERT_NEAR(t.latency_p99_us, 1830, 0);
  assert_int_equal(t.latency_samples, 812);
  SG_ASSERT_NEAR(t.loop_period_median_us, 1000, 0);
  SG_ASSERT_NEAR(t.loop_jitter_us, 125, 0);
  SG_ASSERT_NEAR(t.loop_max_us, 2100, 0);
  SG_ASSERT_NEAR(t.bus_load_mean_pct, 38.7, 0);
  SG_ASSERT_NEAR(t.bus_load_max_pct, 40.2, 0);
  const Timing none = timing_from_plant_report(nlohmann::json::object());
  assert_false(none.have_latency || none.have_loop || none.have_bus);
}

// A log with 3 load events (and one truncated one), statuses: periodic, transition 2, the same
// transition repeated, transition 3 (FT_SILENT), a periodic one adding SERVO_ERROR: 3 events, 2
// transitions, both fault bits.
static void the_lcm_log_is_counted(void** state) {
  (void)state;
  const std::string p = scratch() + "/t.lcmlog";
  {
    lcm::LogFile log(p, "w");
    assert_true(log.good());
    int64_t t = 1;
    auto put = [&](const char* ch, const std::vector<uint8_t>& b) {
      lcm::LogEvent e;
      e.eventnum = t;
      e.timestamp = t++;
      e.channel = ch;
      e.datalen = static_cast<int32_t>(b.size());
      e.data = const_cast<uint8_t*>(b.data());
      log.writeEvent(&e);
    };
    auto enc_ev = [](int step) {
      load_test_event_t m{};
      m.test_id = "t";
      m.kind = "load";
      m.step = step;
      std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      return b;
    };
    auto enc_st = [](int reason, int counter, int faults = 0) {
      hand_status_t m{};
      m.reason = static_cast<int16_t>(reason);
      m.counter = static_cast<int16_t>(counter);
      m.faults = faults;
      std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      return b;
    };
    for (int i = 1; i <= 3; ++i) put(channels::kLoadTest, enc_ev(i));
    std::vector<uint8_t> cut = enc_ev(4);
    cut.resize(cut.size() - 3);
    put(channels::kLoadTest, cut);
    put(channels::kHandStatus, enc_st(SG_REASON_PERIODIC, 1));
    put(channels::kHandStatus, enc_st(SG_REASON_HOST_REQUEST, 2));
    put(channels::kHandStatus, enc_st(SG_REASON_HOST_REQUEST, 2));
    put(channels::kHandStatus, enc_st(SG_REASON_FAULT, 3, SG_FAULT_FT_SILENT));
    put(channels::kHandStatus, enc_st(SG_REASON_PERIODIC, 3, SG_FAULT_FT_SILENT | SG_FAULT_SERVO_ERROR));
  }
  Observation o;
  read_lcm_log_counts(p, o);
  assert_true(o.log_read);
  assert_int_equal(o.events_logged, 3);
  assert_int_equal(o.transitions_logged, 2);
  assert_int_equal(static_cast<int>(o.log_faults), static_cast<int>(SG_FAULT_FT_SILENT | SG_FAULT_SERVO_ERROR));
  Observation none;
  read_lcm_log_counts(scratch() + "/none.lcmlog", none);
  assert_false(none.log_read);
}

static void the_csv_and_plots_are_written(void** state) {
  (void)state;
  const std::string csv = scratch() + "/ts.csv";
  write_timeseries_csv(csv, 50, [](size_t i) {
    TimeseriesRow r;
    r.t_s = 0.01 * static_cast<double>(i);
    r.mode = i < 25 ? 2 : 3;
    r.faults = i > 40 ? 4u : 0u;
    for (int f = 0; f < 3; ++f) {
      r.planned_N[f] = 2.6;
      r.commanded_N[f] = 5.2;
      r.measured_N[f] = 2.5 + 0.001 * static_cast<double>(i);
      r.true_N[f] = 2.55;
      r.disp_m[f] = 1e-5 * static_cast<double>(i) * f;
    }
    r.load_N = i > 30 ? 2.3 : 0;
    r.contacts = 3;
    return r;
  });
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  assert_string_equal(header.c_str(),
                      "t_s,mode,faults,load_N,contacts,planned_N_0,planned_N_1,planned_N_2,commanded_N_0,commanded_N_1,commanded_N_2,"
                      "measured_N_0,measured_N_1,measured_N_2,"
                      "true_N_0,true_N_1,true_N_2,disp_x_m,disp_y_m,disp_z_m,rotation_rad");
  for (int i = 0; i <= 41; ++i) std::getline(in, row);
  assert_string_equal(row.c_str(), "0.4100,3,4,2.3,3,2.6,2.6,2.6,5.2,5.2,5.2,2.541,2.541,2.541,2.55,2.55,2.55,0,0.00041,0.00082,0");
  const std::vector<std::string> pngs = write_scenario_plots(csv, scratch(), "test", 3);
  assert_int_equal(static_cast<int>(pngs.size()), 3);
  for (const std::string& p : pngs) {
    struct stat sb{};
    assert_int_equal(stat(p.c_str(), &sb), 0);
    assert_true(sb.st_size > 1000);
  }
}

static void the_table_ends_with_the_count(void** state) {
  (void)state;
  ScenarioResult a, b;
  a.spec = *find_scenario("nominal");
  a.verdict.passed = true;
  a.verdict.outcome = "2/2 loads held, released";
  b.spec = *find_scenario("ft_silent");
  b.verdict.passed = false;
  b.verdict.checks.push_back({"RELEASE for FT_SILENT", false, "never"});
  const std::string t = hil_report_table({a, b});
  const size_t last = t.rfind("hil: ");
  assert_true(last != std::string::npos);
  assert_string_equal(t.substr(last).c_str(), "hil: 1 passed, 1 failed\n");
  assert_true(t.find("FAIL RELEASE for FT_SILENT: never") != std::string::npos);
  HilPlan hp;
  hp.path = "plan.json";
  const nlohmann::json j = hil_report_json({a, b}, hp, "posix");
  assert_string_equal(j["format"].get<std::string>().c_str(), kHilFormat);
  assert_int_equal(j["passed"].get<int>(), 1);
  assert_int_equal(j["failed"].get<int>(), 1);
  assert_int_equal(static_cast<int>(j["scenarios"].size()), 2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(failsafe_times_are_read_from_the_bus_log),
      cmocka_unit_test(bus_load_is_counted_per_second_from_the_bus_log),
      cmocka_unit_test(the_plant_report_gives_the_timing_figures),
      cmocka_unit_test(the_lcm_log_is_counted),
      cmocka_unit_test(the_csv_and_plots_are_written),
      cmocka_unit_test(the_table_ends_with_the_count),
  };
  const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
  if (failed == 0) std::system(("rm -rf '" + scratch() + "'").c_str());
  return failed;
}
