// Tests for can/can_hub: the faults follow the documented seeded draw (can_hub.hpp) exactly --
// the expected drops, corruptions and swaps are computed here from a second implementation of
// that draw and compared with what three nodes received, with the hub's own counters, with its
// candump log and with its faults file; delays hold frames back; run-time control datagrams
// change the faults of a running softgrasp-canhub process; bad settings are refused.
#include "sg_test.hpp"

#include <sys/socket.h>
#include <sys/un.h>

#include <cstring>
#include <fstream>
#include <map>

#include "can_test_support.hpp"
#include "softgrasp/can/can_log.hpp"
#include "softgrasp/can/sim_bus.hpp"
#include "softgrasp/common/error.hpp"

using namespace softgrasp;
using cantest::Child;
using cantest::HubThread;
using cantest::TempDir;

namespace {

const std::string kHubBin = std::string(SOFTGRASP_BIN_DIR) + "/softgrasp-canhub";

// What a receiver should see for one forwarded frame: its sequence number, or -1 (corrupted).
struct Expect {
  std::vector<int> seen;      // in order
  uint64_t dropped = 0, corrupted = 0, reordered = 0;
  bool held_at_end = false;
};

// The hub's fault model, written out again from its specification in can_hub.hpp.
Expect model(uint64_t seed, const HubFaults& f, int n) {
  std::mt19937_64 g(seed);
  auto u = [&g] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  Expect e;
  bool holding = false;
  int held = 0;
  for (int i = 0; i < n; ++i) {
    const double ud = u(), uc = u(), ur = u();
    (void)g();
    if (ud < f.drop) { ++e.dropped; continue; }
    const bool corrupt = uc < f.corrupt;
    if (corrupt) ++e.corrupted;
    const int v = corrupt ? -1 : i;
    if (ur < f.reorder && !holding) { holding = true; held = v; continue; }
    e.seen.push_back(v);
    if (holding) { e.seen.push_back(held); holding = false; ++e.reordered; }
  }
  if (holding) { e.seen.push_back(held); e.held_at_end = true; }
  return e;
}

std::vector<int> drain(CanBus& b, uint64_t* malformed) {
  std::vector<int> got;
  for (;;) {
    CanFrame f{};
    const CanStatus s = b.receive(f, 0);
    if (s == CanStatus::kTimeout) break;
    if (s == CanStatus::kMalformed) { got.push_back(-1); ++*malformed; continue; }
    if (s != CanStatus::kOk) break;
    got.push_back(cantest::seq_of(f));
  }
  return got;
}

size_t count_lines_starting(const std::string& path, const std::string& word) {
  std::ifstream in(path);
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    const size_t p = line.find(") ");
    if (p != std::string::npos && line.compare(p + 2, word.size(), word) == 0) ++n;
  }
  return n;
}

std::string field(const std::string& report, const std::string& key) {
  const size_t p = report.find(key + "=");
  if (p == std::string::npos) return "?";
  const size_t e = report.find(' ', p);
  return report.substr(p + key.size() + 1, e == std::string::npos ? std::string::npos : e - p - key.size() - 1);
}

}  // namespace

static void faults_follow_the_seeded_model(void** /*state*/) {
  TempDir d;
  HubOptions o;
  o.name = "faulty";
  o.dir = d.path;
  o.seed = 20261213;
  o.faults.drop = 0.2;
  o.faults.corrupt = 0.1;
  o.faults.reorder = 0.15;
  o.reorder_hold_ms = 5000;  // a held frame always waits for its successor in this test
  o.log_path = d.path + "/faulty.log";
  const int n = 300;
  const Expect want = model(o.seed, o.faults, n);
  // Independent sanity of the model itself: the counts are near n p.
  assert_true(want.dropped > 40 && want.dropped < 80);
  assert_true(want.corrupted > 10 && want.corrupted < 45);
  assert_true(want.reordered > 15);
  auto h = std::make_unique<HubThread>(o);
  const std::string url = "sim:" + d.path + "/faulty";
  auto a = open_can_bus(url), b = open_can_bus(url), c = open_can_bus(url);
  assert_true(h->wait_clients(3));
  std::vector<int> got_b, got_c;
  uint64_t mal_b = 0, mal_c = 0;
  // Bursts of 4 stay below the kernel's queue of 10 datagrams per socket (net.unix.max_dgram_qlen).
  for (int i = 0; i < n; ++i) {
    assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x250, static_cast<uint16_t>(i)), 1000)), static_cast<int>(CanStatus::kOk));
    if (i % 4 == 3 || i == n - 1) {
      assert_true(h->wait_received(static_cast<uint64_t>(i + 1) - 0, true));
      for (int v : drain(*b, &mal_b)) got_b.push_back(v);
      for (int v : drain(*c, &mal_c)) got_c.push_back(v);
    }
  }
  const HubStats s = h->hub->stats();
  assert_int_equal(s.received, n);
  assert_int_equal(s.dropped, want.dropped);
  assert_int_equal(s.corrupted, want.corrupted);
  assert_int_equal(s.reordered, want.reordered);
  assert_int_equal(s.queue_full, 0);
  assert_int_equal(s.pending, want.held_at_end ? 1 : 0);
  assert_int_equal(s.forwarded, n - want.dropped - (want.held_at_end ? 1 : 0));
  CanFrame none{};
  assert_int_equal(static_cast<int>(a->receive(none, 0)), static_cast<int>(CanStatus::kTimeout));  // no echo
  h.reset();  // stopping the hub sends a still-held frame out
  for (int v : drain(*b, &mal_b)) got_b.push_back(v);
  for (int v : drain(*c, &mal_c)) got_c.push_back(v);
  for (const auto* got : {&got_b, &got_c}) {
    assert_int_equal(got->size(), want.seen.size());
    for (size_t k = 0; k < want.seen.size(); ++k)
      SG_ASSERT_TRUE_MSG((*got)[k] == want.seen[k], "position %zu: got %d, the model says %d", k, (*got)[k], want.seen[k]);
  }
  assert_int_equal(mal_b, want.corrupted);
  assert_int_equal(mal_c, want.corrupted);
  assert_int_equal(a->stats().rx_frames + a->stats().rx_malformed, 0);
  // The candump log holds exactly the uncorrupted forwarded frames, in bus order.
  const auto log = read_candump_log(o.log_path);
  std::vector<int> logged;
  for (const auto& r : log) {
    assert_string_equal(r.iface.c_str(), "faulty");
    CanFrame f{};
    assert_true(log_record_to_frame(r, f));
    logged.push_back(cantest::seq_of(f));
  }
  std::vector<int> clean;
  for (int v : want.seen)
    if (v >= 0) clean.push_back(v);
  assert_true(logged == clean);
  // One note per fault in the faults file.
  const std::string notes = d.path + "/faulty.faults";
  assert_int_equal(count_lines_starting(notes, "drop "), want.dropped);
  assert_int_equal(count_lines_starting(notes, "corrupt "), want.corrupted);
  assert_int_equal(count_lines_starting(notes, "reorder "), want.reordered);
  assert_int_equal(count_lines_starting(notes, "exit "), 1);
}

static void a_delay_holds_frames_back_in_order(void** /*state*/) {
  TempDir d;
  HubOptions o;
  o.name = "slow";
  o.dir = d.path;
  HubThread h(o);
  const std::string url = "sim:" + d.path + "/slow";
  auto a = open_can_bus(url), b = open_can_bus(url);
  assert_true(h.wait_clients(2));
  HubFaults f;
  f.delay_ms = 40;
  h.hub->set_faults(f);
  const auto t0 = std::chrono::steady_clock::now();
  for (uint16_t i = 0; i < 3; ++i) assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x120, i), 100)), static_cast<int>(CanStatus::kOk));
  for (uint16_t i = 0; i < 3; ++i) {
    CanFrame got{};
    assert_int_equal(static_cast<int>(b->receive(got, 3000)), static_cast<int>(CanStatus::kOk));
    assert_int_equal(cantest::seq_of(got), i);
  }
  // A lower bound only: the hub must not have let them through before their delay.
  const auto waited_ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count();
  SG_ASSERT_TRUE_MSG(waited_ms >= 40, "frames arrived after %lld ms, before the 40 ms delay", static_cast<long long>(waited_ms));
  assert_int_equal(h.hub->stats().delayed, 3);
}

static void a_slow_node_gets_every_frame_in_order(void** /*state*/) {
  TempDir d;
  HubOptions o;
  o.name = "burst";
  o.dir = d.path;
  HubThread h(o);
  const std::string url = "sim:" + d.path + "/burst";
  auto a = open_can_bus(url), b = open_can_bus(url);
  assert_true(h.wait_clients(2));
  // 60 frames while b reads nothing: more than the kernel queues per socket.
  const int n = 60;
  // (a's send waits for room in the hub's own queue.)
  for (int i = 0; i < n; ++i)
    assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x190, static_cast<uint16_t>(i)), 1000)), static_cast<int>(CanStatus::kOk));
  int qlen = 0;
  std::ifstream("/proc/sys/net/unix/max_dgram_qlen") >> qlen;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (h.hub->stats().forwarded < static_cast<uint64_t>(n) && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (qlen > 0 && qlen < n) SG_ASSERT_TRUE_MSG(h.hub->stats().backlog > 0, "no backlog with a kernel queue of %d", qlen);
  for (int i = 0; i < n; ++i) {
    CanFrame got{};
    assert_int_equal(static_cast<int>(b->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
    assert_int_equal(cantest::seq_of(got), i);
  }
  const HubStats s = h.hub->stats();
  assert_int_equal(s.queue_full, 0);
  assert_int_equal(s.backlog, 0);
  assert_int_equal(s.deliveries, n);
}

static void bad_settings_are_refused(void** /*state*/) {
  HubFaults f;
  std::string why;
  assert_true(apply_hub_setting("drop=0.25", f, &why));
  SG_ASSERT_NEAR(f.drop, 0.25, 0);
  assert_true(apply_hub_setting("delay_ms=12", f, &why));
  assert_int_equal(f.delay_ms, 12);
  assert_false(apply_hub_setting("drop=1.5", f, &why));
  assert_true(why.find("0..1") != std::string::npos);
  assert_false(apply_hub_setting("drop=abc", f, &why));
  assert_false(apply_hub_setting("delay_ms=-1", f, &why));
  assert_false(apply_hub_setting("jitter=3", f, &why));
  assert_true(why.find("unknown setting 'jitter'") != std::string::npos);
  assert_false(apply_hub_setting("drop", f, &why));
  SG_ASSERT_NEAR(f.drop, 0.25, 0);  // a refused setting changes nothing
  TempDir d;
  HubOptions o;
  o.name = "dup";
  o.dir = d.path;
  o.faults.corrupt = 2.0;
  try {
    CanHub bad(o);
    fail_msg("hub accepted corrupt=2");
  } catch (const InputError& e) {
    assert_true(std::string(e.what()).find("corrupt") != std::string::npos);
  }
  o.faults.corrupt = 0;
  CanHub first(o);
  try {
    CanHub second(o);
    fail_msg("two hubs on one bus");
  } catch (const InputError& e) {
    assert_true(std::string(e.what()).find("already serves") != std::string::npos);
  }
}

static void a_hub_process_takes_control_datagrams(void** /*state*/) {
  TempDir d;
  Child hub;
  hub.start({kHubBin, "ctl", "--dir", d.path, "--seed", "3", "--log", d.path + "/ctl.log"}, true);
  std::string line;
  assert_true(hub.read_line(line, 5000));
  SG_ASSERT_TRUE_MSG(line == "softgrasp-canhub: bus ctl ready at " + d.path + "/ctl.hub", "banner: %s", line.c_str());
  const std::string target = d.path + "/ctl";
  auto a = open_can_bus("sim:" + target), b = open_can_bus("sim:" + target);
  std::string ans = sim_hub_control(target, "set drop=1");
  SG_ASSERT_TRUE_MSG(ans.rfind("ok drop=1 ", 0) == 0, "answer: %s", ans.c_str());
  for (uint16_t i = 0; i < 5; ++i) assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x111, i), 100)), static_cast<int>(CanStatus::kOk));
  ans = sim_hub_control(target, "stats");  // answered after the 5 frames: same socket queue
  SG_ASSERT_TRUE_MSG(field(ans, "dropped") == "5" && field(ans, "forwarded") == "0" && field(ans, "clients") == "2", "%s", ans.c_str());
  CanFrame got{};
  assert_int_equal(static_cast<int>(b->receive(got, 50)), static_cast<int>(CanStatus::kTimeout));
  ans = sim_hub_control(target, "set drop=0");
  assert_true(ans.rfind("ok drop=0 ", 0) == 0);
  for (uint16_t i = 10; i < 13; ++i) assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x111, i), 100)), static_cast<int>(CanStatus::kOk));
  for (uint16_t i = 10; i < 13; ++i) {
    assert_int_equal(static_cast<int>(b->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
    assert_int_equal(cantest::seq_of(got), i);
  }
  ans = sim_hub_control(target, "set drop=2");
  SG_ASSERT_TRUE_MSG(ans.rfind("error ", 0) == 0 && ans.find("0..1") != std::string::npos, "%s", ans.c_str());
  ans = sim_hub_control(target, "reboot");
  SG_ASSERT_TRUE_MSG(ans.rfind("error unknown command 'reboot'", 0) == 0, "%s", ans.c_str());
  ans = sim_hub_control(target, "faults");
  SG_ASSERT_TRUE_MSG(ans == "ok drop=0 corrupt=0 reorder=0 delay_ms=0", "%s", ans.c_str());
  assert_int_equal(hub.stop(SIGTERM), 0);
  const std::string err = hub.drain_err();
  SG_ASSERT_TRUE_MSG(err.find("exit received=8 forwarded=3 deliveries=3 dropped=5") != std::string::npos, "stderr: %s", err.c_str());
  assert_int_equal(read_candump_log(d.path + "/ctl.log").size(), 3);
  assert_int_equal(count_lines_starting(d.path + "/ctl.faults", "drop "), 5);
  assert_int_equal(count_lines_starting(d.path + "/ctl.faults", "set "), 2);
  // The hub removed its socket: nodes now see the bus down.
  assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x111, 1), 100)), static_cast<int>(CanStatus::kDown));
}

static void the_hub_binary_rejects_bad_options(void** /*state*/) {
  TempDir d;
  for (const std::vector<std::string>& args : {std::vector<std::string>{kHubBin, "x", "--dir", d.path, "--drop", "2"},
                                               std::vector<std::string>{kHubBin, "bad name", "--dir", d.path},
                                               std::vector<std::string>{kHubBin}}) {
    Child c;
    c.start(args, true);
    int st = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    pid_t r = 0;
    while ((r = waitpid(c.pid, &st, WNOHANG)) == 0 && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    assert_true(r == c.pid);
    c.pid = -1;
    assert_true(WIFEXITED(st));
    SG_ASSERT_TRUE_MSG(WEXITSTATUS(st) == 2, "%s %s: exit %d", args.back().c_str(), args.size() > 1 ? args[1].c_str() : "", WEXITSTATUS(st));
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(faults_follow_the_seeded_model),
      cmocka_unit_test(a_delay_holds_frames_back_in_order),
      cmocka_unit_test(a_slow_node_gets_every_frame_in_order),
      cmocka_unit_test(bad_settings_are_refused),
      cmocka_unit_test(a_hub_process_takes_control_datagrams),
      cmocka_unit_test(the_hub_binary_rejects_bad_options),
  };
  return cmocka_run_group_tests_name("can/can_hub", tests, nullptr, nullptr);
}
