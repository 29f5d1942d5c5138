// The serial0 relay (host/softgrasp/hil/can_serial_relay.cpp) without QEMU: the guest's end of
// the byte stream is one end of a Unix stream socketpair played by the test, the bus is an
// in-process sim hub with a host node. Checks:
//   - the acceptance filter set equals the ID map of hand_protocol.h written out by hand
//     (sensors 0x000-0x07F, host 0x100-0x17F), for every 11-bit ID;
//   - guest -> bus: lines split at arbitrary byte boundaries arrive as the same frames, a
//     malformed line is counted and not sent, STATUS/HAND_HB frames are counted as the hand's;
//   - bus -> guest: of one frame per 11-bit ID, exactly the 256 accepted ones arrive, in order,
//     as the SLCAN lines sg_slcan_encode makes, and the other 1792 are counted as filtered;
//   - a queued frame older than max_age_ms is dropped when its turn comes (expired), newer ones
//     go through;
//   - guest frames the bus cannot take yet (hub not reading) wait and then all arrive, in
//     order, none lost;
//   - a guest that does not read gets exactly in_flight_lines lines; the rest wait in the
//     queue, and beyond queue_frames the oldest are dropped (counted): after the guest reads
//     again it has frames 0..in_flight-1 followed by the newest queue_frames, nothing else.
#include "sg_test.hpp"

#include <sys/ioctl.h>
#include <sys/socket.h>

#include "host/can/can_test_support.hpp"
#include "softgrasp/hil/can_serial_relay.hpp"

using namespace softgrasp;
using cantest::HubThread;
using cantest::TempDir;

namespace {

int64_t mono_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Rig {
  TempDir dir;
  std::unique_ptr<HubThread> hub;
  std::unique_ptr<CanBus> host;
  int sv[2] = {-1, -1};  // sv[0]: the relay's end, sv[1]: the guest's
  std::unique_ptr<hil::CanSerialRelay> relay;
  explicit Rig(hil::CanSerialRelayOptions opt = {}) {
    HubOptions o;
    o.name = "r";
    o.dir = dir.path;
    hub = std::make_unique<HubThread>(o);
    host = open_can_bus("sim:" + dir.path + "/r");
    assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, sv), 0);
    relay = std::make_unique<hil::CanSerialRelay>(sv[0], open_can_bus("sim:" + dir.path + "/r"), opt);
    assert_true(hub->wait_clients(2));
  }
  ~Rig() {
    relay.reset();
    for (int fd : sv)
      if (fd >= 0) close(fd);
    hub->stop();
  }
  // Steps the relay for up to ms, reading the guest end into *guest when given; stops early when
  // done() says so.
  template <class Done>
  void run(int ms, std::string* guest, Done done) {
    const int64_t end = mono_us() + ms * 1000;
    while (mono_us() < end && !done()) {
      relay->step(mono_us());
      if (guest) {
        char b[4096];
        const ssize_t n = read(sv[1], b, sizeof b);
        if (n > 0) guest->append(b, static_cast<size_t>(n));
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }
};

std::string line_of(const CanFrame& f) {
  char l[SG_SLCAN_MAX_LINE];
  const size_t n = sg_slcan_encode(&f, l, sizeof l);
  return std::string(l, n);
}

CanFrame frame(uint16_t id, uint8_t dlc, uint8_t seed) {
  CanFrame f{};
  f.id = id;
  f.dlc = dlc;
  for (uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(seed + 17 * i);
  return f;
}

}  // namespace

static void filter_set_is_the_sensor_and_host_ranges(void** /*state*/) {
  int accepted = 0;
  for (uint16_t id = 0; id < 0x800; ++id) {
    const bool expected = id <= 0x07F || (id >= 0x100 && id <= 0x17F);
    SG_ASSERT_TRUE_MSG(sg_can_hand_accepts(id) == expected, "id 0x%03X: accepts %d, expected %d", id, sg_can_hand_accepts(id), expected);
    accepted += expected;
  }
  assert_int_equal(accepted, 256);
  // every ID the host sends is accepted, none the hand sends
  for (uint16_t id : {SG_ID_COMMAND, SG_ID_HOST_HB, SG_ID_TLM_CFG, SG_ID_SP_POINT + 2u, SG_ID_SP_DIR + 2u, SG_ID_GAINS + 2u})
    assert_true(sg_can_hand_accepts(id));
  for (uint16_t id : {SG_ID_STATUS, SG_ID_HAND_HB, SG_ID_TLM_JOINTS, SG_ID_TLM_FORCE + 2u, SG_ID_TLM_TORQUE + 2u})
    assert_false(sg_can_hand_accepts(id));
}

static void guest_lines_become_frames(void** /*state*/) {
  Rig r;
  const std::vector<CanFrame> sent = {frame(SG_ID_STATUS, 8, 1), frame(0x020, 0, 0), frame(SG_ID_HAND_HB, 4, 9),
                                      frame(SG_ID_TLM_TORQUE + 1, 6, 3)};
  std::string bytes;
  for (size_t i = 0; i < sent.size(); ++i) {
    bytes += line_of(sent[i]);
    if (i == 1) bytes += "t12G1\r";  // not hex: malformed, dropped
  }
  // written in pieces of 1, 2, 3.. bytes, splitting lines anywhere
  size_t at = 0;
  for (size_t k = 1; at < bytes.size(); ++k) {
    const size_t n = std::min(k % 7 + 1, bytes.size() - at);
    assert_int_equal(write(r.sv[1], bytes.data() + at, n), static_cast<ssize_t>(n));
    at += n;
    r.relay->step(mono_us());
  }
  std::vector<CanFrame> got;
  r.run(2000, nullptr, [&] {
    CanFrame f{};
    while (r.host->receive(f, 0) == CanStatus::kOk) got.push_back(f);
    return got.size() >= sent.size();
  });
  assert_int_equal(got.size(), sent.size());
  for (size_t i = 0; i < sent.size(); ++i) {
    assert_int_equal(got[i].id, sent[i].id);
    assert_int_equal(got[i].dlc, sent[i].dlc);
    assert_memory_equal(got[i].data, sent[i].data, sent[i].dlc);
  }
  const hil::CanSerialRelayStats s = r.relay->stats();
  assert_int_equal(s.guest_frames, 4);
  assert_int_equal(s.guest_malformed, 1);
  assert_int_equal(s.hand_frames, 2);
  assert_int_equal(s.bus_tx_failures, 0);
  assert_int_equal(s.bytes_from_guest, bytes.size());
}

static void only_accepted_ids_reach_the_guest_in_order(void** /*state*/) {
  Rig r;
  std::string expected, guest;
  for (uint16_t id = 0; id < 0x800; ++id) {
    const CanFrame f = frame(id, static_cast<uint8_t>(id % 9), static_cast<uint8_t>(id));
    if (id <= 0x07F || (id >= 0x100 && id <= 0x17F)) expected += line_of(f);
    assert_int_equal(static_cast<int>(r.host->send(f, 100)), static_cast<int>(CanStatus::kOk));
    // the guest keeps reading while the frames come (the queue of 32 never fills)
    const uint64_t want = r.relay->stats().bus_frames + 1;
    r.run(1000, &guest, [&] { return r.relay->stats().bus_frames >= want; });
  }
  r.run(5000, &guest, [&] { return guest.size() >= expected.size() && r.relay->stats().bus_frames == 0x800; });
  assert_int_equal(guest.size(), expected.size());
  assert_true(guest == expected);
  r.run(200, &guest, [&] { return r.relay->stats().taken_by_guest == 256; });
  const hil::CanSerialRelayStats s = r.relay->stats();
  assert_int_equal(s.bus_frames, 0x800);
  assert_int_equal(s.filtered, 0x800 - 256);
  assert_int_equal(s.to_guest, 256);
  assert_int_equal(s.taken_by_guest, 256);
  assert_int_equal(s.overruns, 0);
  assert_int_equal(s.latency_samples, 256);
  assert_true(s.latency_median_us >= 0 && s.latency_median_us <= s.latency_p99_us && s.latency_p99_us <= s.latency_max_us);
  assert_int_equal(s.bytes_to_guest, expected.size());
}

static void a_guest_that_does_not_read_bounds_the_queue(void** /*state*/) {
  hil::CanSerialRelayOptions opt;
  opt.in_flight_lines = 8;
  opt.queue_frames = 5;
  opt.max_age_ms = 0;  // no age bound here: only the frame bounds
  Rig r(opt);
  const int n = 20;
  std::vector<CanFrame> sent;
  for (int i = 0; i < n; ++i) sent.push_back(frame(SG_ID_SP_POINT, 8, static_cast<uint8_t>(i)));
  // 0..7 one at a time: each is written at once (the first calibrates the socket accounting)
  for (int i = 0; i < 8; ++i) {
    assert_int_equal(static_cast<int>(r.host->send(sent[static_cast<size_t>(i)], 100)), static_cast<int>(CanStatus::kOk));
    r.run(2000, nullptr, [&] { return r.relay->stats().to_guest == static_cast<uint64_t>(i + 1); });
  }
  assert_true(r.relay->stats().line_truesize > 0);
  // 8..19 while 8 lines are in flight: they queue, and the queue keeps the newest 5
  for (int i = 8; i < n; ++i) assert_int_equal(static_cast<int>(r.host->send(sent[static_cast<size_t>(i)], 100)), static_cast<int>(CanStatus::kOk));
  r.run(2000, nullptr, [&] { return r.relay->stats().bus_frames == static_cast<uint64_t>(n); });
  r.run(50, nullptr, [] { return false; });
  hil::CanSerialRelayStats s = r.relay->stats();
  assert_int_equal(s.to_guest, opt.in_flight_lines);
  assert_int_equal(s.taken_by_guest, 0);
  assert_int_equal(s.overruns, n - 8 - 5);
  int waiting = 0;
  assert_int_equal(ioctl(r.sv[1], FIONREAD, &waiting), 0);
  assert_int_equal(waiting, 8 * static_cast<int>(line_of(sent[0]).size()));
  // the guest reads again: the 8 in flight, then the newest 5 (the oldest were dropped)
  std::string guest;
  std::string expected;
  for (int i = 0; i < 8; ++i) expected += line_of(sent[static_cast<size_t>(i)]);
  for (int i = n - 5; i < n; ++i) expected += line_of(sent[static_cast<size_t>(i)]);
  r.run(2000, &guest, [&] { return guest.size() >= expected.size() && r.relay->stats().taken_by_guest == 13; });
  assert_true(guest == expected);
  s = r.relay->stats();
  assert_int_equal(s.to_guest, 13);
  assert_int_equal(s.taken_by_guest, 13);
}

static void frames_older_than_the_age_bound_are_dropped(void** /*state*/) {
  hil::CanSerialRelayOptions opt;
  opt.in_flight_lines = 2;
  opt.queue_frames = 64;
  opt.max_age_ms = 40;
  Rig r(opt);
  std::vector<CanFrame> sent;
  for (int i = 0; i < 7; ++i) sent.push_back(frame(SG_ID_SP_DIR, 8, static_cast<uint8_t>(i)));
  for (int i = 0; i < 2; ++i) {  // 0, 1 in flight (written at once), the guest not reading
    assert_int_equal(static_cast<int>(r.host->send(sent[static_cast<size_t>(i)], 100)), static_cast<int>(CanStatus::kOk));
    r.run(2000, nullptr, [&] { return r.relay->stats().to_guest == static_cast<uint64_t>(i + 1); });
  }
  for (int i = 2; i < 5; ++i) assert_int_equal(static_cast<int>(r.host->send(sent[static_cast<size_t>(i)], 100)), static_cast<int>(CanStatus::kOk));
  r.run(2000, nullptr, [&] { return r.relay->stats().bus_frames == 5; });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // 2, 3, 4 are now older than 40 ms
  for (int i = 5; i < 7; ++i) assert_int_equal(static_cast<int>(r.host->send(sent[static_cast<size_t>(i)], 100)), static_cast<int>(CanStatus::kOk));
  r.run(2000, nullptr, [&] { return r.relay->stats().bus_frames == 7; });
  // the guest reads: 0, 1, then the fresh 5, 6 (their age is well under the bound as they are
  // written the moment the guest takes the first two)
  std::string guest, expected = line_of(sent[0]) + line_of(sent[1]) + line_of(sent[5]) + line_of(sent[6]);
  r.run(2000, &guest, [&] { return guest.size() >= expected.size() && r.relay->stats().taken_by_guest == 4; });
  assert_true(guest == expected);
  const hil::CanSerialRelayStats s = r.relay->stats();
  assert_int_equal(s.expired, 3);
  assert_int_equal(s.overruns, 0);
  assert_int_equal(s.to_guest, 4);
}

static void guest_frames_wait_for_a_busy_bus_in_order(void** /*state*/) {
  Rig r;
  r.hub->stop();  // the hub stops reading: its socket queue fills (net.unix.max_dgram_qlen)
  const int n = 60;
  std::string bytes;
  std::vector<CanFrame> sent;
  for (int i = 0; i < n; ++i) {
    sent.push_back(frame(SG_ID_TLM_JOINTS, 8, static_cast<uint8_t>(i)));
    bytes += line_of(sent.back());
  }
  assert_int_equal(write(r.sv[1], bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  for (int k = 0; k < 20; ++k) r.relay->step(mono_us());
  hil::CanSerialRelayStats s = r.relay->stats();
  assert_int_equal(s.guest_frames, n);
  assert_true(s.bus_tx_retries > 0);  // the bus refused some: they wait
  assert_int_equal(s.bus_tx_failures, 0);
  // the hub reads again (driven here): every frame arrives, in order
  std::vector<CanFrame> got;
  const int64_t end = mono_us() + 5000000;
  while (mono_us() < end && got.size() < sent.size()) {
    r.hub->hub->poll_once(1);
    r.relay->step(mono_us());
    CanFrame f{};
    while (r.host->receive(f, 0) == CanStatus::kOk) got.push_back(f);
  }
  assert_int_equal(got.size(), sent.size());
  for (size_t i = 0; i < sent.size(); ++i) assert_int_equal(got[i].data[0], sent[i].data[0]);
  assert_int_equal(r.relay->stats().bus_tx_failures, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(filter_set_is_the_sensor_and_host_ranges),
      cmocka_unit_test(guest_lines_become_frames),
      cmocka_unit_test(only_accepted_ids_reach_the_guest_in_order),
      cmocka_unit_test(a_guest_that_does_not_read_bounds_the_queue),
      cmocka_unit_test(frames_older_than_the_age_bound_are_dropped),
      cmocka_unit_test(guest_frames_wait_for_a_busy_bus_in_order),
  };
  return cmocka_run_group_tests_name("hil/can_serial_relay", tests, nullptr, nullptr);
}
