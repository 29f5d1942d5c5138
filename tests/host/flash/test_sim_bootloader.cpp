// The simulated STM32 bootloader, byte for byte against AN3155 frames written out by hand here
// (not produced by the client under test): autobaud, Get, Get ID, Read, Write, Extended Erase,
// Go, the NACK cases, the flash rule (programming only onto erased bytes), erase timing and the
// injected faults.
#include "sg_test.hpp"

#include <vector>

#include "softgrasp/flash/sim_bootloader.hpp"

using namespace softgrasp::flash;
using Bytes = std::vector<uint8_t>;

static Bytes feed(SimBootloader& d, const Bytes& in) {
  for (uint8_t b : in) d.receive(b);
  Bytes out(d.pending_output());
  d.take_output(out.data(), out.size());
  return out;
}

static SimConfig fast() {
  SimConfig c;
  c.erase_time_scale = 0.001;
  return c;
}

static void test_autobaud_get_getid(void**) {
  SimBootloader d(fast());
  assert_true(feed(d, {0x00, 0xFF, 0x55}).empty());  // before 0x7F everything is ignored
  assert_true(feed(d, {0x7F}) == Bytes({0x79}));
  // Get: ACK, N = 11 (12 bytes follow), v3.1, the F4 command list, ACK.
  const Bytes get = {0x79, 0x0B, 0x31, 0x00, 0x01, 0x02, 0x11, 0x21, 0x31, 0x44, 0x63, 0x73, 0x82, 0x92, 0x79};
  assert_true(feed(d, {0x00, 0xFF}) == get);
  assert_true(feed(d, {0x02, 0xFD}) == Bytes({0x79, 0x01, 0x04, 0x13, 0x79}));  // PID 0x413
  assert_true(feed(d, {0x01, 0xFE}) == Bytes({0x79, 0x31, 0x00, 0x00, 0x79}));
  assert_true(feed(d, {0x02, 0xFC}) == Bytes({0x1F}));  // wrong complement
  assert_true(feed(d, {0x43, 0xBC}) == Bytes({0x1F}));  // legacy Erase: not on the F4
  assert_true(feed(d, {0x7F, 0x7F}) == Bytes({0x1F}));  // a second autobaud is a bad command
}

static void test_write_read_and_erased_rule(void**) {
  SimBootloader d(fast());
  feed(d, {0x7F});
  // Write 4 bytes at 0x08000100: address 08 00 01 00, XOR 09; N-1 = 03, data, XOR(03,DE,AD,BE,EF).
  const uint8_t x = 0x03 ^ 0xDE ^ 0xAD ^ 0xBE ^ 0xEF;
  assert_true(feed(d, {0x31, 0xCE}) == Bytes({0x79}));
  assert_true(feed(d, {0x08, 0x00, 0x01, 0x00, 0x09}) == Bytes({0x79}));
  assert_true(feed(d, {0x03, 0xDE, 0xAD, 0xBE, 0xEF, x}) == Bytes({0x79}));
  assert_int_equal(d.flash()[0x100], 0xDE);
  assert_int_equal(d.flash()[0x103], 0xEF);
  // Read 6 bytes from 0x080000FE: N-1 = 05, complement FA.
  assert_true(feed(d, {0x11, 0xEE, 0x08, 0x00, 0x00, 0xFE, 0xF6, 0x05, 0xFA}) ==
              Bytes({0x79, 0x79, 0x79, 0xFF, 0xFF, 0xDE, 0xAD, 0xBE, 0xEF}));
  // The same block again: the bytes are programmed, not erased -> NACK, flash unchanged.
  assert_true(feed(d, {0x31, 0xCE, 0x08, 0x00, 0x01, 0x00, 0x09, 0x03, 0x11, 0x22, 0x33, 0x44,
                       uint8_t(0x03 ^ 0x11 ^ 0x22 ^ 0x33 ^ 0x44)}) == Bytes({0x79, 0x79, 0x1F}));
  assert_int_equal(d.flash()[0x100], 0xDE);
  // A bad block checksum NACKs; an unaligned address NACKs; an address outside memory NACKs.
  assert_true(feed(d, {0x31, 0xCE, 0x08, 0x00, 0x02, 0x00, 0x0A, 0x03, 1, 2, 3, 4, 0x00}) == Bytes({0x79, 0x79, 0x1F}));
  assert_true(feed(d, {0x31, 0xCE, 0x08, 0x00, 0x02, 0x02, 0x08}) == Bytes({0x79, 0x1F}));
  assert_true(feed(d, {0x11, 0xEE, 0x09, 0x00, 0x00, 0x00, 0x09}) == Bytes({0x79, 0x1F}));  // past 1 MiB
}

static void test_extended_erase_sectors_and_time(void**) {
  SimConfig c = fast();
  c.initial_fill = 0x00;
  SimBootloader d(c);
  feed(d, {0x7F});
  // Erase sectors 1 and 4: N-1 = 0x0001, 0x0001, 0x0004, XOR = 00^01^00^01^00^04 = 04.
  assert_true(feed(d, {0x44, 0xBB, 0x00, 0x01, 0x00, 0x01, 0x00, 0x04, 0x04}) == Bytes({0x79, 0x79}));
  // RM0090: sector 1 = 0x08004000..0x08007FFF, sector 4 = 0x08010000..0x0801FFFF.
  assert_int_equal(d.flash()[0x3FFF], 0x00);
  assert_int_equal(d.flash()[0x4000], 0xFF);
  assert_int_equal(d.flash()[0x7FFF], 0xFF);
  assert_int_equal(d.flash()[0x8000], 0x00);
  assert_int_equal(d.flash()[0x10000], 0xFF);
  assert_int_equal(d.flash()[0x1FFFF], 0xFF);
  assert_int_equal(d.flash()[0x20000], 0x00);
  // Typical times 250 ms (16 KiB) + 550 ms (64 KiB), times the scale 0.001.
  SG_ASSERT_NEAR(d.counters().erase_time_ms, 0.8, 1e-9);
  // Bad checksum, sector 12 of a 12-sector part, and a bank erase: NACK.
  assert_true(feed(d, {0x44, 0xBB, 0x00, 0x00, 0x00, 0x02, 0x00}) == Bytes({0x79, 0x1F}));
  assert_true(feed(d, {0x44, 0xBB, 0x00, 0x00, 0x00, 0x0C, 0x0C}) == Bytes({0x79, 0x1F}));
  assert_true(feed(d, {0x44, 0xBB, 0xFF, 0xFE, 0x01}) == Bytes({0x79, 0x1F}));
  // Mass erase FF FF 00: every byte erased, 4 x 250 + 550 + 7 x 1000 ms more.
  assert_true(feed(d, {0x44, 0xBB, 0xFF, 0xFF, 0x00}) == Bytes({0x79, 0x79}));
  assert_int_equal(std::count(d.flash().begin(), d.flash().end(), uint8_t(0xFF)), 1024 * 1024);
  SG_ASSERT_NEAR(d.counters().erase_time_ms, 0.8 + 8.55, 1e-9);
}

static void test_go(void**) {
  SimBootloader d(fast());
  feed(d, {0x7F});
  assert_true(feed(d, {0x21, 0xDE, 0x00, 0x00, 0x00, 0x00, 0x00}) == Bytes({0x79, 0x1F}));  // 0: no memory
  assert_false(d.running());
  assert_true(feed(d, {0x21, 0xDE, 0x08, 0x00, 0x00, 0x00, 0x08}) == Bytes({0x79, 0x79}));
  assert_true(d.running());
  assert_int_equal(d.go_address(), 0x08000000u);
  assert_true(feed(d, {0x7F, 0x00, 0xFF}).empty());  // the application does not speak AN3155
  d.reboot();
  assert_true(feed(d, {0x7F}) == Bytes({0x79}));
}

static Bytes write_frame(uint32_t a, uint8_t fill) {
  Bytes f = {0x31, 0xCE, uint8_t(a >> 24), uint8_t(a >> 16), uint8_t(a >> 8), uint8_t(a), 0};
  f[6] = f[2] ^ f[3] ^ f[4] ^ f[5];
  f.push_back(0x0F);  // 16 bytes
  uint8_t x = 0x0F;
  for (int i = 0; i < 16; ++i) {
    f.push_back(fill);
    x ^= fill;
  }
  f.push_back(x);
  return f;
}

static void test_faults(void**) {
  SimConfig c = fast();
  c.faults.nack_write = 2;
  c.faults.drop_in_write = 3;
  c.faults.reset_in_write = 4;
  SimBootloader d(c);
  feed(d, {0x7F});
  assert_true(feed(d, write_frame(0x08000000, 0x11)) == Bytes({0x79, 0x79, 0x79}));  // write 1: fine
  assert_true(feed(d, write_frame(0x08000010, 0x22)) == Bytes({0x79, 0x79, 0x1F}));  // write 2: NACK
  assert_int_equal(d.flash()[0x10], 0xFF);
  // Write 3 loses a byte: the device waits for one more; a filler completes it with a bad checksum.
  assert_true(feed(d, write_frame(0x08000020, 0x33)) == Bytes({0x79, 0x79}));
  assert_true(feed(d, {0xFF}) == Bytes({0x1F}));
  assert_int_equal(d.flash()[0x20], 0xFF);
  // Write 4: reset half way; silent until a new autobaud, nothing programmed.
  assert_true(feed(d, write_frame(0x08000030, 0x44)) == Bytes({0x79, 0x79}));
  assert_int_equal(d.counters().resets, 1);
  assert_true(feed(d, Bytes(300, 0xFF)).empty());
  assert_true(feed(d, {0x7F}) == Bytes({0x79}));
  assert_int_equal(d.flash()[0x30], 0xFF);
  // Write 5 (the retry of the second block): faults fire once.
  assert_true(feed(d, write_frame(0x08000010, 0x22)) == Bytes({0x79, 0x79, 0x79}));
  assert_int_equal(d.flash()[0x10], 0x22);
  // nack_command: the 2nd command of a fresh device is NACKed whatever it is.
  SimConfig c2 = fast();
  c2.faults.nack_command = 2;
  SimBootloader e(c2);
  feed(e, {0x7F});
  assert_int_equal(feed(e, {0x02, 0xFD}).size(), 5);
  assert_true(feed(e, {0x02, 0xFD}) == Bytes({0x1F}));
  assert_int_equal(feed(e, {0x02, 0xFD}).size(), 5);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_autobaud_get_getid),
      cmocka_unit_test(test_write_read_and_erased_rule),
      cmocka_unit_test(test_extended_erase_sectors_and_time),
      cmocka_unit_test(test_go),
      cmocka_unit_test(test_faults),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
