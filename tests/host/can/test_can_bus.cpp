// Tests for can/can_bus: URL parsing into scheme, target and bit rate; every malformed URL and
// every unopenable bus is an InputError naming the URL and saying what to do.
#include "sg_test.hpp"

#include "can_test_support.hpp"
#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/slcan_bus.hpp"
#include "softgrasp/common/error.hpp"

using namespace softgrasp;

namespace {

void expect_error(const std::string& url, const char* piece) {
  try {
    open_can_bus(url);
    fail_msg("opened \"%s\"", url.c_str());
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == url, "\"%s\": field is \"%s\"", url.c_str(), e.field().c_str());
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(piece) != std::string::npos, "\"%s\": \"%s\" lacks \"%s\"", url.c_str(), e.what(), piece);
  }
}

}  // namespace

static void urls_split_into_their_parts(void** /*state*/) {
  CanUrl u = parse_can_url("socketcan:can0");
  assert_string_equal(u.scheme.c_str(), "socketcan");
  assert_string_equal(u.target.c_str(), "can0");
  u = parse_can_url("slcan:/dev/ttyACM0");
  assert_string_equal(u.scheme.c_str(), "slcan");
  assert_string_equal(u.target.c_str(), "/dev/ttyACM0");
  assert_int_equal(u.bitrate_bps, 1000000);  // the hand bus (hand_protocol.h SG_CAN_BITRATE_BPS)
  assert_int_equal(u.bitrate_bps, SG_CAN_BITRATE_BPS);
  u = parse_can_url("slcan:/dev/serial/by-id/usb-CANable@500000");
  assert_string_equal(u.target.c_str(), "/dev/serial/by-id/usb-CANable");
  assert_int_equal(u.bitrate_bps, 500000);
  u = parse_can_url("sim:hand");
  assert_string_equal(u.scheme.c_str(), "sim");
  assert_string_equal(u.target.c_str(), "hand");
}

static void slcan_bitrates_map_to_s_codes(void** /*state*/) {
  // Lawicel SLCAN: S0..S8 = 10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M
  const long rates[] = {10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000};
  for (int i = 0; i < 9; ++i) assert_int_equal(slcan_bitrate_code(rates[i]), i);
  assert_int_equal(slcan_bitrate_code(83333), -1);
  assert_int_equal(slcan_bitrate_code(0), -1);
}

static void bad_urls_are_input_errors(void** /*state*/) {
  expect_error("", "not a CAN bus URL");
  expect_error("can0", "not a CAN bus URL");
  expect_error("vcan:can0", "unknown CAN bus scheme 'vcan'");
  expect_error("socketcan:", "missing interface name");
  expect_error("slcan:", "missing serial device");
  expect_error("slcan:@500000", "missing serial device");
  expect_error("slcan:/dev/ttyACM0@fast", "not a number");
  expect_error("slcan:/dev/ttyACM0@", "not a number");
  expect_error("slcan:/dev/ttyACM0@83333", "no SLCAN S-code");
  expect_error("sim:", "missing bus name");
  expect_error("sim:/tmp/", "missing sim bus name");
  expect_error("sim:two words", "only letters");
  expect_error("sim:/" + std::string(100, 'd') + "/bus", "too long");
  expect_error("socketcan:averyveryverylongname", "longer than 15");
}

static void unopenable_buses_say_what_to_do(void** /*state*/) {
  cantest::TempDir d;
  expect_error("sim:" + d.path + "/nobody", "softgrasp-canhub nobody");
  expect_error("slcan:" + d.path + "/ttyACM9", "ttyACM9");
  // socketcan: either this kernel has no AF_CAN (pointing at slcan:/sim:), or no such interface.
  try {
    open_can_bus("socketcan:sgnone0");
    fail_msg("opened socketcan:sgnone0");
  } catch (const InputError& e) {
    const std::string m = e.what();
    SG_ASSERT_TRUE_MSG((m.find("AF_CAN") != std::string::npos && m.find("slcan:") != std::string::npos && m.find("sim:") != std::string::npos) ||
                           m.find("no CAN interface 'sgnone0'") != std::string::npos,
                       "%s", m.c_str());
  }
}

static void statuses_have_names(void** /*state*/) {
  assert_string_equal(to_string(CanStatus::kOk), "ok");
  assert_string_equal(to_string(CanStatus::kTimeout), "timeout");
  assert_string_equal(to_string(CanStatus::kMalformed), "malformed");
  assert_string_equal(to_string(CanStatus::kDown), "down");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(urls_split_into_their_parts),
      cmocka_unit_test(slcan_bitrates_map_to_s_codes),
      cmocka_unit_test(bad_urls_are_input_errors),
      cmocka_unit_test(unopenable_buses_say_what_to_do),
      cmocka_unit_test(statuses_have_names),
  };
  return cmocka_run_group_tests_name("can/can_bus", tests, nullptr, nullptr);
}
