// softgrasp-plant on LCM udpm, inside a private network namespace this test makes (nothing
// reaches a real interface: only loopback exists there): it publishes plant_state_t at its
// nominal 100 Hz, obeys plant_command_t (fixture off, a load, quit: it then writes its report
// and exits 0 by itself), counts a hand_setpoints_t and a malformed command without stopping.
// The test stands in for the firmware (three ptys) and the bus (the hub in-process).
// Needs root for `ip netns`; without it the test says it is skipped and why.
#include "sg_test.hpp"

#include <fcntl.h>
#include <termios.h>

#include <lcm/lcm-cpp.hpp>

#include "host/can/can_test_support.hpp"
#include "plant_test_support.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/plant_command_t.hpp"
#include "softgrasp/plant_state_t.hpp"

using namespace softgrasp;
using cantest::Child;
using cantest::HubThread;
using cantest::TempDir;

namespace {

std::string g_self;

struct StateSink {
  int count = 0;
  softgrasp::plant_state_t last{};
  void on(const lcm::ReceiveBuffer*, const std::string&, const softgrasp::plant_state_t* s) {
    ++count;
    last = *s;
  }
};

// Pumps until `done` holds or max_ms pass: what is tested is that the messages come, not how
// fast a loaded machine lets them come (a 436 ms stall once left 5 states in a fixed 0.5 s).
template <class Done>
void pump_until(lcm::LCM& lc, Done done, int max_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(max_ms);
  while (!done() && std::chrono::steady_clock::now() < end) lc.handleTimeout(10);
}

int bad(const std::string& why) {
  std::fprintf(stderr, "in the namespace: %s\n", why.c_str());
  return 1;
}

// Runs inside the namespace (re-executed by the test); 0 = every check held.
int plant_over_udpm() {
  TempDir d;
  HubOptions o;
  o.name = "hil";
  o.dir = d.path;
  HubThread hub(o);
  int master[3];
  std::string slave[3];
  for (int f = 0; f < 3; ++f) {
    master[f] = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master[f] < 0 || grantpt(master[f]) != 0 || unlockpt(master[f]) != 0) return bad("no pty");
    slave[f] = ptsname(master[f]);
  }
  const std::string plan = d.path + "/plan.json", report = d.path + "/plant.json";
  std::ofstream(plan) << planttest::kApplePlan;
  const std::string url = channels::kDefaultUrl;
  lcm::LCM lc(url);
  if (!lc.good()) return bad("LCM " + url + " does not open");
  StateSink sink;
  lc.subscribe(channels::kPlantState, &StateSink::on, &sink);
  Child plant;
  plant.start({planttest::kPlantBin, "--servo", slave[0], slave[1], slave[2], "--can", "sim:hil", "--can-dir", d.path, "--plan",
               plan, "--object-position", "0", "0", "0.5", "--lcm-url", url, "--report", report, "--quiet"},
              true);
  std::string line;
  if (!plant.read_line(line, 10000) || line != "softgrasp-plant ready") return bad("no ready line");

  // 100 Hz nominal: 25 states take 0.25 s; up to 10 s are allowed for a stalled machine.
  pump_until(lc, [&] { return sink.count >= 25; }, 10000);
  if (sink.count < 25) return bad("only " + std::to_string(sink.count) + " plant_state_t in 10 s");
  if (!sink.last.fixture) return bad("the fixture should hold the object at start");
  if (std::fabs(sink.last.object_p_H_m[2] - 0.5) > 1e-9) return bad("the object moved in the fixture");
  if (std::fabs(sink.last.q_rad[0][1] + 0.3) > 1e-9) return bad("finger 0 is not at its home flex1 = -0.3 rad");

  softgrasp::plant_command_t c{};
  c.utime = 1;
  c.kind = "fixture";
  c.value = 0;
  lc.publish(channels::kPlantCommand, &c);
  c.kind = "load";
  c.wrench[2] = 1.0;  // 1 N up on the free object
  c.ramp_s = 0;
  lc.publish(channels::kPlantCommand, &c);
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  lc.publish(channels::kPlantCommand, junk, sizeof junk);
  softgrasp::hand_setpoints_t sp{};
  sp.utime = 42;
  lc.publish(channels::kSetpoints, &sp);
  // 0.3 s on an idle machine; the same up to 10 s on a stalled one.
  const int seen = sink.count;
  pump_until(lc, [&] { return sink.count >= seen + 30 && !sink.last.fixture && sink.last.object_p_H_m[2] > 0.5 + 1e-3; }, 10000);
  if (sink.last.fixture) return bad("the fixture is still on after 'fixture 0'");
  if (std::fabs(sink.last.load[2] - 1.0) > 1e-12) return bad("the load is not applied: " + std::to_string(sink.last.load[2]));
  if (!(sink.last.object_p_H_m[2] > 0.5 + 1e-3)) return bad("1 N did not lift the free object");

  c.kind = "quit";
  c.note = "end of test";
  lc.publish(channels::kPlantCommand, &c);
  const int rc = plant.wait(3000);
  if (rc != 0) return bad("plant exit " + std::to_string(rc) + " after quit");
  nlohmann::json r;
  try {
    r = nlohmann::json::parse(std::ifstream(report));
  } catch (const std::exception& e) {
    return bad(std::string("report: ") + e.what());
  }
  if (r["counters"]["plant_commands"] != 3) return bad("plant_commands " + r["counters"]["plant_commands"].dump());
  if (r["counters"]["setpoints"] != 1) return bad("setpoints " + r["counters"]["setpoints"].dump());
  if (r["realtime"]["lcm_malformed"] != 1) return bad("lcm_malformed " + r["realtime"]["lcm_malformed"].dump());
  if (r["object"]["fixture"] != false) return bad("report: fixture");
  for (int f = 0; f < 3; ++f) close(master[f]);
  hub.stop();
  return 0;
}

}  // namespace

static void plant_speaks_lcm_udpm_in_a_private_namespace(void** /*state*/) {
  if (geteuid() != 0 || std::system("ip -V >/dev/null 2>&1") != 0) {
    std::printf("SKIPPED: udpm needs root and iproute2 for a private network namespace (never the real interfaces)\n");
    skip();  // counted as skipped by run_suites.sh, not as passed
  }
  if (access(planttest::kPlantBin.c_str(), X_OK) != 0) fail_msg("%s not built", planttest::kPlantBin.c_str());
  const std::string ns = "sg-plant-" + std::to_string(getpid());
  const std::string setup = "ip netns add " + ns + " && ip netns exec " + ns + " ip link set lo up && ip netns exec " + ns +
                            " ip route add 224.0.0.0/4 dev lo";
  const int s = std::system(setup.c_str());
  int rc = -1;
  if (s == 0) {
    const int st = std::system(("ip netns exec " + ns + " " + g_self + " --in-netns").c_str());
    rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  }
  std::system(("ip netns del " + ns + " 2>/dev/null").c_str());
  assert_int_equal(s, 0);
  assert_int_equal(rc, 0);
}

int main(int argc, char** argv) {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  g_self = n > 0 ? std::string(self, static_cast<size_t>(n)) : argv[0];
  if (argc >= 2 && std::string(argv[1]) == "--in-netns") return plant_over_udpm();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(plant_speaks_lcm_udpm_in_a_private_namespace),
  };
  return cmocka_run_group_tests_name("plant/plant_lcm", tests, nullptr, nullptr);
}
