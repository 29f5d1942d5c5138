// Tests for can/sim_bus: nodes on the simulated bus through an in-process hub hear every other
// node and never themselves; bytes on the wire are the firmware's SLCAN lines; malformed
// datagrams are counted, never fatal (at the hub and at a node); a vanished hub is kDown, also
// for a node that only listens; a restarted hub learns of its listeners again.
#include "sg_test.hpp"

#include <sys/socket.h>
#include <sys/un.h>

#include <cstring>

#include "can_test_support.hpp"
#include "softgrasp/can/sim_bus.hpp"
#include "softgrasp/common/error.hpp"
// slcan.h has no extern "C" guard of its own (firmware C header).
extern "C" {
#include "softgrasp_fw/slcan.h"
}

using namespace softgrasp;
using cantest::HubThread;
using cantest::TempDir;

namespace {

HubOptions opts(const TempDir& d, const char* name) {
  HubOptions o;
  o.name = name;
  o.dir = d.path;
  return o;
}

bool same(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.dlc == b.dlc && std::memcmp(a.data, b.data, a.dlc) == 0;
}

// A raw Unix datagram socket bound in the bus directory: a misbehaving node.
struct RawNode {
  int fd = -1;
  std::string path;
  sockaddr_un hub{};
  RawNode(const TempDir& d, const char* name, const char* bus) {
    path = d.path + "/" + name;
    fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strcpy(a.sun_path, path.c_str());
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    hub.sun_family = AF_UNIX;
    std::strcpy(hub.sun_path, (d.path + "/" + bus + ".hub").c_str());
  }
  ~RawNode() { close(fd); unlink(path.c_str()); }
  bool send(const void* p, size_t n) { return sendto(fd, p, n, 0, reinterpret_cast<sockaddr*>(&hub), sizeof hub) == static_cast<ssize_t>(n); }
  bool send(const std::string& s) { return send(s.data(), s.size()); }
  // One datagram within timeout_ms, or "" on timeout.
  std::string recv_one(int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return "";
    char b[256];
    const ssize_t n = recv(fd, b, sizeof b, 0);
    return n > 0 ? std::string(b, static_cast<size_t>(n)) : "";
  }
};

}  // namespace

static void three_nodes_hear_every_other_node(void** /*state*/) {
  TempDir d;
  HubThread h(opts(d, "bus3"));
  const std::string url = "sim:" + d.path + "/bus3";
  auto a = open_can_bus(url), b = open_can_bus(url), c = open_can_bus(url);
  assert_true(h.wait_clients(3));
  std::vector<CanBus*> nodes = {a.get(), b.get(), c.get()};
  for (size_t s = 0; s < 3; ++s) {
    const CanFrame f = cantest::seq_frame(static_cast<uint16_t>(0x300 + s), static_cast<uint16_t>(1000 + s));
    assert_int_equal(static_cast<int>(nodes[s]->send(f, 100)), static_cast<int>(CanStatus::kOk));
    for (size_t r = 0; r < 3; ++r) {
      if (r == s) continue;
      CanFrame got{};
      assert_int_equal(static_cast<int>(nodes[r]->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
      SG_ASSERT_TRUE_MSG(same(got, f), "node %zu got id %03X from node %zu", r, got.id, s);
    }
  }
  assert_true(h.wait_received(3));
  for (size_t r = 0; r < 3; ++r) {  // no echo: nothing else is waiting anywhere
    CanFrame got{};
    assert_int_equal(static_cast<int>(nodes[r]->receive(got, 30)), static_cast<int>(CanStatus::kTimeout));
    assert_int_equal(nodes[r]->stats().tx_frames, 1);
    assert_int_equal(nodes[r]->stats().rx_frames, 2);
  }
  const HubStats s = h.hub->stats();
  assert_int_equal(s.received, 3);
  assert_int_equal(s.forwarded, 3);
  assert_int_equal(s.deliveries, 6);  // 3 frames x 2 other nodes
  assert_int_equal(s.joined, 3);
  c.reset();  // a closing node says bye
  assert_true(h.wait_clients(2));
}

static void the_wire_carries_the_firmware_slcan_line(void** /*state*/) {
  TempDir d;
  HubThread h(opts(d, "wire"));
  RawNode raw(d, "raw.sock", "wire");
  assert_true(raw.send("", 0));  // announce
  assert_true(h.wait_clients(1));
  auto a = open_can_bus("sim:" + d.path + "/wire");
  CanFrame f{};
  sg_pack_host_hb(0x2A, &f);
  assert_int_equal(static_cast<int>(a->send(f, 100)), static_cast<int>(CanStatus::kOk));
  // HOST_HB (0x101, DLC 2, counter 0x2A, flags 0) as the POSIX port puts it on its socket.
  assert_string_equal(raw.recv_one(2000).c_str(), "t10122A00\r");
  // ... and a line from a raw node (the firmware's format) reaches the host node decoded.
  assert_true(raw.send("t1814070000FF\r"));
  CanFrame got{};
  assert_int_equal(static_cast<int>(a->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(got.id, 0x181);
  assert_int_equal(got.dlc, 4);
  assert_int_equal(got.data[0], 0x07);
  assert_int_equal(got.data[3], 0xFF);
}

static void malformed_datagrams_are_counted_not_fatal(void** /*state*/) {
  TempDir d;
  HubThread h(opts(d, "bad"));
  const std::string url = "sim:" + d.path + "/bad";
  auto a = open_can_bus(url), b = open_can_bus(url);
  RawNode raw(d, "raw.sock", "bad");
  const std::string big(400, 't');
  const char binary[] = {'\x00', '\xFF', '\r'};
  // not SLCAN, truncated, extended (the sim bus is 2.0A), overlong, bad hex, DLC 9, binary
  for (const std::string& m : {std::string("garbage"), std::string("t12"), std::string("T1234567810\r"), big,
                               std::string("t12G100\r"), std::string("t1239000000000000000000\r"), std::string(binary, 3)})
    assert_true(raw.send(m));
  const CanFrame f = cantest::seq_frame(0x222, 7);
  assert_int_equal(static_cast<int>(a->send(f, 100)), static_cast<int>(CanStatus::kOk));
  CanFrame got{};
  assert_int_equal(static_cast<int>(b->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
  assert_true(same(got, f));  // the bus still works after the garbage
  assert_true(h.wait_received(1));
  HubStats s = h.hub->stats();
  assert_int_equal(s.malformed, 7);
  assert_int_equal(s.received, 1);
  assert_int_equal(s.clients, 2);  // a node that only sent garbage is not on the bus
  // A node receiving garbage: the hub corrupts every line, b must reject and count it.
  HubFaults all_bad;
  all_bad.corrupt = 1.0;
  h.hub->set_faults(all_bad);
  assert_int_equal(static_cast<int>(a->send(f, 100)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(static_cast<int>(b->receive(got, 2000)), static_cast<int>(CanStatus::kMalformed));
  assert_int_equal(b->stats().rx_malformed, 1);
  h.hub->set_faults(HubFaults{});
  assert_int_equal(static_cast<int>(a->send(f, 100)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(static_cast<int>(b->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
  assert_true(same(got, f));
  assert_int_equal(b->stats().rx_frames, 2);
  // Sending a frame CanFrame cannot carry on the wire is refused, not sent.
  CanFrame bad = f;
  bad.dlc = 9;
  assert_int_equal(static_cast<int>(a->send(bad, 100)), static_cast<int>(CanStatus::kMalformed));
}

static void a_vanished_hub_is_down(void** /*state*/) {
  TempDir d;
  auto h = std::make_unique<HubThread>(opts(d, "gone"));
  auto a = open_can_bus("sim:" + d.path + "/gone");
  h.reset();  // hub stops and removes its socket
  CanFrame got{};
  assert_int_equal(static_cast<int>(a->send(cantest::seq_frame(0x100, 1), 100)), static_cast<int>(CanStatus::kDown));
  assert_int_equal(static_cast<int>(a->receive(got, 10)), static_cast<int>(CanStatus::kDown));
}

static void a_listening_node_rejoins_a_restarted_hub(void** /*state*/) {
  TempDir d;
  const std::string url = "sim:" + d.path + "/again";
  auto h = std::make_unique<HubThread>(opts(d, "again"));
  auto listener = open_can_bus(url);
  h.reset();
  h = std::make_unique<HubThread>(opts(d, "again"));  // the new hub knows nobody
  CanFrame got{};
  // Within about a second of waiting the listener announces itself again.
  assert_int_equal(static_cast<int>(listener->receive(got, 1100)), static_cast<int>(CanStatus::kTimeout));
  assert_true(h->wait_clients(1));
  auto talker = open_can_bus(url);
  assert_int_equal(static_cast<int>(talker->send(cantest::seq_frame(0x181, 9), 100)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(static_cast<int>(listener->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(cantest::seq_of(got), 9);
}

static void a_killed_hub_process_is_down_for_a_listener(void** /*state*/) {
  TempDir d;
  cantest::Child hub;
  hub.start({std::string(SOFTGRASP_BIN_DIR) + "/softgrasp-canhub", "killed", "--dir", d.path});
  std::string line;
  assert_true(hub.read_line(line, 5000));
  auto listener = open_can_bus("sim:" + d.path + "/killed");
  assert_int_equal(hub.stop(SIGKILL), -1);  // its socket file stays behind
  CanFrame got{};
  CanStatus s = CanStatus::kTimeout;
  for (int k = 0; k < 3 && s == CanStatus::kTimeout; ++k) s = listener->receive(got, 600);
  assert_int_equal(static_cast<int>(s), static_cast<int>(CanStatus::kDown));
}

static void opening_without_a_hub_says_how_to_start_one(void** /*state*/) {
  TempDir d;
  try {
    open_can_bus("sim:" + d.path + "/nohub");
    fail_msg("opened a sim bus without a hub");
  } catch (const InputError& e) {
    const std::string m = e.what();
    SG_ASSERT_TRUE_MSG(m.find("softgrasp-canhub nohub") != std::string::npos, "%s", m.c_str());
    SG_ASSERT_TRUE_MSG(e.field() == "sim:" + d.path + "/nohub", "field %s", e.field().c_str());
  }
  // A stale socket file (hub killed): refused connection, same advice.
  const std::string stale = d.path + "/stale.hub";
  {
    const int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strcpy(a.sun_path, stale.c_str());
    assert_int_equal(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    close(fd);
  }
  try {
    open_can_bus("sim:" + d.path + "/stale");
    fail_msg("opened a sim bus with a dead hub");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("softgrasp-canhub stale") != std::string::npos, "%s", e.what());
  }
  // The default directory comes from SOFTGRASP_CAN_DIR.
  setenv("SOFTGRASP_CAN_DIR", d.path.c_str(), 1);
  const SimBusPaths p = sim_bus_paths("hand", "sim:hand");
  assert_string_equal(p.hub.c_str(), (d.path + "/hand.hub").c_str());
  unsetenv("SOFTGRASP_CAN_DIR");
  assert_string_equal(sim_bus_default_dir().c_str(), "/tmp/softgrasp-can");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(three_nodes_hear_every_other_node),
      cmocka_unit_test(the_wire_carries_the_firmware_slcan_line),
      cmocka_unit_test(malformed_datagrams_are_counted_not_fatal),
      cmocka_unit_test(a_vanished_hub_is_down),
      cmocka_unit_test(a_listening_node_rejoins_a_restarted_hub),
      cmocka_unit_test(a_killed_hub_process_is_down_for_a_listener),
      cmocka_unit_test(opening_without_a_hub_says_how_to_start_one),
  };
  return cmocka_run_group_tests_name("can/sim_bus", tests, nullptr, nullptr);
}
