// softgrasp-plant as a program: bad arguments and files (exit 2, the message naming the flag or
// file), devices that cannot be opened (exit 1), and a live run in which the test stands in for
// the firmware -- three ptys it opened (Dynamixel packets on them) and a node on the simulated
// CAN bus (an F/T request) -- then SIGTERM: exit 0 and the report written.
#include "sg_test.hpp"

#include <fcntl.h>
#include <termios.h>

#include "host/can/can_test_support.hpp"
#include "plant_test_support.hpp"
extern "C" {
#include "softgrasp_fw/dynamixel.h"
#include "softgrasp_fw/ft_sensor.h"
#include "softgrasp_fw/servo_map.h"
}

using namespace softgrasp;
using cantest::Child;
using cantest::HubThread;
using cantest::TempDir;

namespace {

struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) return;
    termios t{};
    tcgetattr(master, &t);
    cfmakeraw(&t);
    tcsetattr(master, TCSANOW, &t);
    slave = ptsname(master);
  }
  ~Pty() {
    if (master >= 0) close(master);
  }
  // One status packet within timeout_ms (bounded), parsed by the firmware's parser.
  bool status(sg_dxl_status_t& st, int timeout_ms) {
    sg_dxl_parser_t p;
    sg_dxl_parser_reset(&p);
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd pf{master, POLLIN, 0};
      if (poll(&pf, 1, 10) <= 0) continue;
      uint8_t b;
      while (read(master, &b, 1) == 1)
        if (sg_dxl_parse_byte(&p, b, &st) == SG_DXL_RX_PACKET) return true;
    }
    return false;
  }
};

std::string plan_file(const TempDir& d, const char* name, const std::string& text) {
  const std::string p = d.path + "/" + name;
  std::ofstream(p) << text;
  return p;
}

void expect_exit(const std::vector<std::string>& args, int code, const std::string& words) {
  std::vector<std::string> argv{planttest::kPlantBin};
  argv.insert(argv.end(), args.begin(), args.end());
  std::string err;
  const int rc = Child::run(argv, &err, 10000);
  SG_ASSERT_TRUE_MSG(rc == code, "exit %d (want %d), stderr: %s", rc, code, err.c_str());
  SG_ASSERT_TRUE_MSG(err.find(words) != std::string::npos, "stderr lacks '%s': %s", words.c_str(), err.c_str());
}

}  // namespace

static void bad_arguments_and_files_exit_2_naming_them(void** /*state*/) {
  if (access(planttest::kPlantBin.c_str(), X_OK) != 0) fail_msg("%s not built", planttest::kPlantBin.c_str());
  TempDir d;
  const std::string good = plan_file(d, "plan.json", planttest::kApplePlan);
  const std::string notplan = plan_file(d, "notplan.json", R"({"object": {"preset": "apple"}})");
  const std::string nomass = plan_file(d, "nomass.json", R"({"format": "softgrasp-plan/1", "input": {
      "object": {"superquadric": {"semi_axes_m": [0.04, 0.04, 0.04], "exponents": [1, 1]}, "material": {"E_Pa": 2e6, "nu": 0.4}, "mu": 0.5},
      "contacts": [{"surface": [0, 0]}, {"surface": [0, 3.14]}], "loads": [{"wrench": [0, 0, -1, 0, 0, 0]}]}})");
  const std::string broken = plan_file(d, "broken.json", "{\"format\": ");
  const std::vector<std::string> servos{"--servo", "/dev/null", "/dev/null", "/dev/null"};
  auto with = [&](std::vector<std::string> a) {
    std::vector<std::string> v = servos;
    v.insert(v.end(), a.begin(), a.end());
    return v;
  };
  expect_exit({}, 2, "--servo");
  expect_exit(with({"--can", "sim:x", "--plan", d.path + "/missing.json"}), 2, "missing.json");
  expect_exit(with({"--can", "sim:x", "--plan", broken}), 2, "broken.json");
  expect_exit(with({"--can", "sim:x", "--plan", notplan}), 2, "format");
  expect_exit(with({"--can", "sim:x", "--plan", nomass}), 2, "input.object.mass_kg");
  expect_exit(with({"--can", "sim:x", "--plan", good, "--object-quat", "0", "0", "0", "0"}), 2, "--object-quat");
  expect_exit(with({"--can", "sim:x", "--plan", good, "--object-position", "0", "0"}), 2, "--object-position");
  expect_exit(with({"--can", "bogus:x", "--plan", good}), 2, "--can");
  expect_exit({"--servo", "/dev/null", "/dev/null", "--can", "sim:x", "--plan", good}, 2, "--servo");
  expect_exit(with({"--can", "sim:x", "--plan", good, "--duration", "-1"}), 2, "--duration");
}

static void devices_that_cannot_be_opened_exit_1(void** /*state*/) {
  TempDir d;
  const std::string good = plan_file(d, "plan.json", planttest::kApplePlan);
  Pty a, b, c;
  expect_exit({"--servo", a.slave, d.path + "/nosuchtty", c.slave, "--can", "sim:" + d.path + "/hil", "--plan", good}, 1,
              "nosuchtty");
  expect_exit({"--servo", a.slave, "/dev/null", c.slave, "--can", "sim:" + d.path + "/hil", "--plan", good}, 1,
              "not a serial line");
  // Every line opens, but no hub runs for the bus.
  expect_exit({"--servo", a.slave, b.slave, c.slave, "--can", "sim:" + d.path + "/hil", "--plan", good}, 1, "--can");
}

static void live_run_answers_then_stops_on_sigterm(void** /*state*/) {
  TempDir d;
  HubOptions o;
  o.name = "hil";
  o.dir = d.path;
  HubThread hub(o);
  auto host = open_can_bus("sim:" + d.path + "/hil");
  assert_true(hub.wait_clients(1));
  const std::string plan = plan_file(d, "plan.json", planttest::kApplePlan), report = d.path + "/plant.json";
  Pty line[3];
  Child plant;
  plant.start({planttest::kPlantBin, "--servo", line[0].slave, line[1].slave, line[2].slave, "--can", "sim:hil", "--can-dir",
               d.path, "--plan", plan, "--object-position", "0", "0", "0.5", "--lcm-url", "memq://", "--report", report,
               "--quiet"},
              true);
  std::string l;
  if (!(plant.read_line(l, 10000) && l == "softgrasp-plant ready")) {
    plant.stop(SIGKILL);
    fail_msg("no ready line; stderr: %s", plant.drain_err().c_str());
  }

  // PING of ID 1 on finger 0's line: FF FF 01 02 00 FC (no error, after the factory 0.5 ms delay).
  uint8_t pkt[16];
  size_t n = sg_dxl_build(pkt, sizeof pkt, 1, SG_DXL_INST_PING, nullptr, 0);
  assert_int_equal(write(line[0].master, pkt, n), static_cast<ssize_t>(n));
  sg_dxl_status_t st{};
  assert_true(line[0].status(st, 2000));
  assert_int_equal(st.id, 1);
  assert_int_equal(st.error, 0);
  assert_int_equal(st.n_params, 0);
  // READ of ID 8 (finger 2, flex1 at home -0.3 rad) on finger 2's line: 512 - 0.3 / rad-per-unit.
  n = sg_dxl_build_read(pkt, sizeof pkt, 8, SG_AX_ADDR_PRESENT_POSITION, 2);
  assert_int_equal(write(line[2].master, pkt, n), static_cast<ssize_t>(n));
  assert_true(line[2].status(st, 2000));
  assert_int_equal(st.id, 8);
  assert_int_equal(st.n_params, 2);
  assert_int_equal(st.params[0] | (st.params[1] << 8), std::lround(512.0 - 0.3 / static_cast<double>(SG_AX_RAD_PER_UNIT)));
  // An F/T data request to sensor 2 (base ID 2): the two data frames 0x020 (DLC 8), 0x021 (DLC 6).
  CanFrame req{};
  req.id = sg_ft_id(2, SG_FT_OP_DATA_A);
  req.dlc = 0;
  assert_int_equal(static_cast<int>(host->send(req, 100)), static_cast<int>(CanStatus::kOk));
  int got = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (got < 2 && std::chrono::steady_clock::now() < end) {
    CanFrame f{};
    if (host->receive(f, 50) != CanStatus::kOk) continue;
    if (f.id == 0x020) { assert_int_equal(f.dlc, 8); ++got; }
    if (f.id == 0x021) { assert_int_equal(f.dlc, 6); ++got; }
  }
  assert_int_equal(got, 2);

  assert_int_equal(plant.stop(SIGTERM, 3000), 0);
  const nlohmann::json r = nlohmann::json::parse(std::ifstream(report));
  assert_string_equal(r["format"].get<std::string>().c_str(), "softgrasp-plant-report/1");
  assert_int_equal(r["counters"]["servo_packets"].get<int>(), 2);
  assert_int_equal(r["counters"]["servo_replies"].get<int>(), 2);
  assert_int_equal(r["counters"]["ft_data_requests"].get<int>(), 1);
  assert_true(r["counters"]["can_frames_rx"].get<int>() >= 1);
  assert_true(r["realtime"]["step_cost_us"]["count"].get<int>() > 0);
  assert_true(access((report + ".tmp." + std::to_string(plant.pid)).c_str(), F_OK) != 0);  // no half-written leftover
  hub.stop();
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bad_arguments_and_files_exit_2_naming_them),
      cmocka_unit_test(devices_that_cannot_be_opened_exit_1),
      cmocka_unit_test(live_run_answers_then_stops_on_sigterm),
  };
  return cmocka_run_group_tests_name("plant/plant_cli", tests, nullptr, nullptr);
}
