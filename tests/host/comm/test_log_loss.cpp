// comm/log_loss: each place a recording can lose messages, counted against a count made here
// another way - the kernel's socket drops against datagrams sent minus datagrams readable, the
// counters' gaps against the numbers left out by hand, lcm-logger's reports against its text.
#include "sg_test.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/log_loss.hpp"
#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/plant_command_t.hpp"

using namespace softgrasp;

static std::string tmp_path(const char* name) {
  return std::string("/tmp/sg-log-loss-") + std::to_string(getpid()) + "-" + name;
}

// A UDP socket on loopback with the smallest receive buffer, sent 2000 datagrams it never reads:
// the kernel drops what does not fit. What it dropped = sent - what can still be read.
static void udp_drops_are_the_datagrams_that_did_not_fit(void**) {
  const int rx = socket(AF_INET, SOCK_DGRAM, 0), tx = socket(AF_INET, SOCK_DGRAM, 0);
  assert_true(rx >= 0 && tx >= 0);
  const int small = 1;  // the kernel raises it to its minimum (SOCK_MIN_RCVBUF)
  setsockopt(rx, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  assert_int_equal(bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  getsockname(rx, reinterpret_cast<sockaddr*>(&a), &len);
  const int64_t before = comm::udp_socket_drops(getpid());
  assert_true(before >= 0);  // our socket is found
  const int sent = 2000;
  char payload[64] = {};
  for (int i = 0; i < sent; ++i) assert_int_equal(sendto(tx, payload, sizeof payload, 0, reinterpret_cast<sockaddr*>(&a), sizeof a), sizeof payload);
  const int64_t dropped = comm::udp_socket_drops(getpid()) - before;
  int readable = 0;
  while (recv(rx, payload, sizeof payload, MSG_DONTWAIT) > 0) ++readable;
  SG_ASSERT_TRUE_MSG(dropped == sent - readable, "drops %lld, sent %d, readable %d", static_cast<long long>(dropped), sent, readable);
  assert_true(dropped > 0);
  close(rx);
  close(tx);
  assert_int_equal(comm::udp_socket_drops(999999999), -1);  // no such process: unknown, not 0
}

// lcm-logger's and LCM's own words (lcm-logger.c, lcm_udpm.c of LCM 1.3.1).
static void the_logger_reports_are_summed(void**) {
  comm::LogLoss l;
  comm::count_logger_reports(
      "Opening log file \"x.00\"\n"
      "Can't write to log fast enough.  Dropped 17 packets\n"
      "Summary: x ti:   1sec Events: 10        (    0 MB )      TPS:     9.99       KB/s:     0.10\n"
      "Can't write to log fast enough.  Dropped 1 packet\n"
      "Dropping message (missing 3 fragments)\n"
      "Dropping message (missing 1 fragments)\n",
      l);
  assert_int_equal(l.logger_dropped, 18);
  assert_int_equal(l.fragments_dropped, 2);
  assert_true(l.any());
  assert_non_null(strstr(l.describe().c_str(), "18 messages dropped by lcm-logger"));
  comm::LogLoss none;
  comm::count_logger_reports("Opening log file \"x.00\"\nSummary: Dropped nothing here\n", none);
  assert_int_equal(none.logger_dropped, 0);  // "Dropped" only counts after lcm-logger's own words
  assert_false(none.any());
  assert_string_equal(none.describe().c_str(), "");
}

template <class T>
static void put(lcm::LogFile& f, const char* channel, const T& m, int64_t t_us) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev;
  ev.eventnum = 0;
  ev.timestamp = t_us;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  f.writeEvent(&ev);
}

// Setpoints 1..10 without 4, 5 and 9, then a restarted sender (1, 2, 4); plant commands 7, 10;
// another type on a third channel. Missing by hand: 3 (4, 5, 9) + 1 (3 after the restart) on
// SOFTGRASP_SETPOINTS, 2 (8, 9) on SOFTGRASP_PLANT_COMMAND.
static void counters_show_the_numbers_left_out(void**) {
  const std::string path = tmp_path("seq.lcmlog");
  {
    lcm::LogFile f(path, "w");
    assert_true(f.good());
    int64_t t = 1000;
    softgrasp::hand_setpoints_t s{};
    for (int seq : {1, 2, 3, 6, 7, 8, 10, 1, 2, 4}) {
      s.seq = seq;
      put(f, "SOFTGRASP_SETPOINTS", s, t += 10);
    }
    softgrasp::plant_command_t c{};
    c.kind = "load";
    for (int seq : {7, 10}) {
      c.seq = seq;
      put(f, "SOFTGRASP_PLANT_COMMAND", c, t += 10);
    }
    softgrasp::hand_setpoints_t other{};
    other.seq = 50;
    put(f, "SOFTGRASP_SETPOINTS_B", other, t += 10);
  }
  comm::LogLoss l;
  comm::count_sequences(path, l);
  std::remove(path.c_str());
  assert_int_equal(l.sequences["SOFTGRASP_SETPOINTS"].received, 10);
  assert_int_equal(l.sequences["SOFTGRASP_SETPOINTS"].missing, 4);
  assert_int_equal(l.sequences["SOFTGRASP_PLANT_COMMAND"].received, 2);
  assert_int_equal(l.sequences["SOFTGRASP_PLANT_COMMAND"].missing, 2);
  assert_int_equal(l.sequences["SOFTGRASP_SETPOINTS_B"].missing, 0);
  assert_int_equal(l.sequence_missing(), 6);
  assert_true(l.any());
  assert_non_null(strstr(l.describe().c_str(), "SOFTGRASP_SETPOINTS: 4 messages missing by their counters (10 recorded)"));
}

// Place 4: what the counters miss beyond the kernel's, LCM's and lcm-logger's own counts was lost
// inside lcm-logger (LCM's per-subscription queue). 6 missing by the counters in two channels,
// 2 dropped by the kernel and 1 by the logger: at least 3 inside; none when the counts cover it.
static void what_the_counts_do_not_cover_was_lost_inside_the_logger(void**) {
  comm::LogLoss l;
  l.socket_dropped = 2;
  l.logger_dropped = 1;
  l.sequences["SOFTGRASP_SETPOINTS"] = {10, 4};
  l.sequences["SOFTGRASP_PLANT_COMMAND"] = {3, 2};
  assert_int_equal(l.unattributed(), 3);
  assert_non_null(strstr(l.describe().c_str(), "at least 3 messages lost inside lcm-logger"));
  l.socket_dropped = 9;  // drops from a channel without a counter too: nothing left to say
  assert_int_equal(l.unattributed(), 0);
  assert_null(strstr(l.describe().c_str(), "inside lcm-logger"));
  l.socket_dropped = -1;  // unknown kernel drops count as none
  assert_int_equal(l.unattributed(), 5);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(udp_drops_are_the_datagrams_that_did_not_fit),
      cmocka_unit_test(the_logger_reports_are_summed),
      cmocka_unit_test(counters_show_the_numbers_left_out),
      cmocka_unit_test(what_the_counts_do_not_cover_was_lost_inside_the_logger),
  };
  return cmocka_run_group_tests_name("log_loss", tests, nullptr, nullptr);
}
