// Tests for the CAN tools (host/apps/softgrasp_candump.cpp, softgrasp_canplayer.cpp) as
// processes on a sim bus: what softgrasp-canplayer replays from a candump log,
// softgrasp-candump records as the same frames (remote, extended, CAN FD and error frames
// skipped and counted by kind); a bad log line is reported as FILE:LINE with exit 2 and nothing is sent; bad URLs
// exit 2 naming the URL.
#include "sg_test.hpp"

#include <fstream>

#include "can_test_support.hpp"
#include "softgrasp/can/can_log.hpp"

using namespace softgrasp;
using cantest::Child;
using cantest::HubThread;
using cantest::TempDir;

namespace {

const std::string kBin = SOFTGRASP_BIN_DIR;

}  // namespace

static void canplayer_to_candump_over_a_sim_bus(void** /*state*/) {
  TempDir d;
  HubOptions o;
  o.name = "tools";
  o.dir = d.path;
  HubThread h(o);
  const std::string url = "sim:" + d.path + "/tools";
  const std::string in = d.path + "/in.log", out = d.path + "/out.log";
  {
    std::ofstream f(in);
    f << "(1436509052.249713) can0 101#2A00\n"
         "(1436509052.259713) can0 100#R\n"            // remote: skipped
         "(1436509052.269713) can0 12345678#01\n"      // extended: skipped
         "(1436509052.271713) can0 20000004#0004000000000000\n"  // error frame (candump -e): skipped
         "(1436509052.273713) can0 123##1000102030405060708090A0B\n"  // CAN FD, 12 bytes: skipped
         "(1436509052.279713) can0 102#00006400\n"
         "(1436509052.289713) can1 180#0000FF0100000007\n";
  }
  Child dump;
  dump.start({kBin + "/softgrasp-candump", url, "--log", out, "--count", "3", "--timeout", "10"}, true);
  assert_true(h.wait_clients(1));
  std::string err;
  assert_int_equal(Child::run({kBin + "/softgrasp-canplayer", in, url}, &err), 0);
  SG_ASSERT_TRUE_MSG(err.find("sent=3 skipped=4 (extended 1, remote 1, CAN FD 1, error 1)") != std::string::npos,
                     "canplayer: %s", err.c_str());
  assert_int_equal(dump.wait(10000), 0);  // exits by itself after --count 3
  const std::string dump_err = dump.drain_err();
  SG_ASSERT_TRUE_MSG(dump_err.find("frames=3 malformed=0") != std::string::npos, "candump: %s", dump_err.c_str());
  const auto sent = read_candump_log(in), got = read_candump_log(out);
  assert_int_equal(got.size(), 3);
  const size_t kept[] = {0, 5, 6};
  for (size_t k = 0; k < 3; ++k) {
    CanLogRecord want = sent[kept[k]];
    want.time_us = got[k].time_us;  // stamped when received
    want.iface = "tools";           // the sim bus name
    SG_ASSERT_TRUE_MSG(got[k] == want, "frame %zu: %s recorded as %s", k, format_candump_line(want).c_str(),
                       format_candump_line(got[k]).c_str());
  }
  // The log's timing was kept: 10 ms, then 10 ms between the frames that were sent (lower bound
  // only; a loaded machine only adds).
  assert_true(got[1].time_us - got[0].time_us >= 20000 - 2000);
}

static void a_bad_log_is_refused_before_anything_is_sent(void** /*state*/) {
  TempDir d;
  HubOptions o;
  o.name = "strict";
  o.dir = d.path;
  HubThread h(o);
  const std::string url = "sim:" + d.path + "/strict";
  const std::string in = d.path + "/bad.log";
  {
    std::ofstream f(in);
    f << "(1.000000) can0 101#2A00\n(1.000001) can0 101#2A0\n";
  }
  std::string err;
  assert_int_equal(Child::run({kBin + "/softgrasp-canplayer", in, url}, &err), 2);
  SG_ASSERT_TRUE_MSG(err.find(in + ":2: ") != std::string::npos && err.find("odd number") != std::string::npos, "%s", err.c_str());
  assert_int_equal(h.hub->stats().received, 0);
  assert_int_equal(Child::run({kBin + "/softgrasp-canplayer", d.path + "/none.log", url}, &err), 2);
  assert_true(err.find("none.log") != std::string::npos);
}

static void bad_urls_exit_2(void** /*state*/) {
  TempDir d;
  std::string err;
  assert_int_equal(Child::run({kBin + "/softgrasp-candump", "can0"}, &err), 2);
  assert_true(err.find("can0: not a CAN bus URL") != std::string::npos);
  assert_int_equal(Child::run({kBin + "/softgrasp-candump", "sim:" + d.path + "/nohub"}, &err), 2);
  assert_true(err.find("softgrasp-canhub nohub") != std::string::npos);
  assert_int_equal(Child::run({kBin + "/softgrasp-candump", "socketcan:can0", "--count", "-1"}, &err), 2);
  assert_int_equal(Child::run({kBin + "/softgrasp-canplayer", d.path + "/x.log", "bogus:x"}, &err), 2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(canplayer_to_candump_over_a_sim_bus),
      cmocka_unit_test(a_bad_log_is_refused_before_anything_is_sent),
      cmocka_unit_test(bad_urls_exit_2),
  };
  return cmocka_run_group_tests_name("can/can_tools", tests, nullptr, nullptr);
}
