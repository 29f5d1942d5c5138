// Tests for can/socketcan_bus: where the kernel has no SocketCAN (these CI machines: no AF_CAN,
// no vcan module) opening is an InputError that says so and points at slcan:
// and sim:, and the live test is skipped with the reason printed. Where AF_CAN and a vcan0
// interface exist (`ip link add vcan0 type vcan; ip link set vcan0 up`), two sockets on vcan0
// exchange a frame both ways (SocketCAN loops frames back to the other sockets of the host).
#include "sg_test.hpp"

#include <net/if.h>

#include <cstdio>
#include <cstring>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/socketcan_bus.hpp"
#include "softgrasp/common/error.hpp"

using namespace softgrasp;

// The reason as a plain array: skip() longjmps, and a std::string alive then would leak.
static void unavailable_reason(char (&why)[256]) {
  std::snprintf(why, sizeof why, "%s", socketcan_unavailable_reason().c_str());
}

static void without_af_can_opening_explains(void** /*state*/) {
  char why[256];
  unavailable_reason(why);
  if (!why[0]) {
    print_message("skipped: this kernel has AF_CAN, the no-SocketCAN message cannot be provoked here\n");
    skip();
  }
  try {
    open_can_bus("socketcan:can0");
    fail_msg("opened socketcan:can0 although %s", why);
  } catch (const InputError& e) {
    const std::string m = e.what();
    SG_ASSERT_TRUE_MSG(e.field() == "socketcan:can0", "field %s", e.field().c_str());
    SG_ASSERT_TRUE_MSG(m.find("EAFNOSUPPORT") != std::string::npos && m.find("slcan:") != std::string::npos &&
                           m.find("sim:") != std::string::npos,
                       "%s", m.c_str());
  }
}

static void frames_cross_a_vcan_interface(void** /*state*/) {
  char why[256];
  unavailable_reason(why);
  if (why[0]) {
    print_message("skipped: %s; the SocketCAN backend is built but cannot run here\n", why);
    skip();
  }
  if (if_nametoindex("vcan0") == 0) {
    print_message("skipped: AF_CAN works but there is no vcan0 (ip link add vcan0 type vcan && ip link set vcan0 up)\n");
    skip();
  }
  auto a = open_can_bus("socketcan:vcan0"), b = open_can_bus("socketcan:vcan0");
  CanFrame f{};
  sg_msg_tlm_cfg_t cfg{20, 100};
  sg_pack_tlm_cfg(&cfg, &f);
  assert_int_equal(static_cast<int>(a->send(f, 100)), static_cast<int>(CanStatus::kOk));
  CanFrame got{};
  assert_int_equal(static_cast<int>(b->receive(got, 1000)), static_cast<int>(CanStatus::kOk));
  sg_msg_tlm_cfg_t back{};
  assert_true(sg_unpack_tlm_cfg(&got, &back));
  assert_int_equal(back.tlm_period_ms, 20);
  assert_int_equal(back.status_period_ms, 100);
  assert_true(a->poll_fd() >= 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(without_af_can_opening_explains),
      cmocka_unit_test(frames_cross_a_vcan_interface),
  };
  return cmocka_run_group_tests_name("can/socketcan_bus", tests, nullptr, nullptr);
}
