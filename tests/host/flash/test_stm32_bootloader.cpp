// The AN3155 client: its exact bytes against frames written out by hand (a scripted port that
// records what the client sends), then every command against the device model in-process
// (SimSerialPort), the resync after a lost byte and the detection of a device reset. The flash
// procedure (flasher.hpp) is checked here too: its erase plan by hand from RM0090's sector map,
// and a full run whose flash content is compared with the image.
#include "sg_test.hpp"

#include <deque>
#include <vector>

#include "softgrasp/common/error.hpp"
#include "softgrasp/flash/flasher.hpp"
#include "softgrasp/flash/sim_bootloader.hpp"
#include "softgrasp/flash/stm32_bootloader.hpp"

using namespace softgrasp;
using namespace softgrasp::flash;
using Bytes = std::vector<uint8_t>;

// Replies from a script, records everything written.
class ScriptPort final : public SerialPort {
 public:
  explicit ScriptPort(Bytes replies) : replies_(replies.begin(), replies.end()) {}
  long write(const uint8_t* d, std::size_t n, int) override {
    sent.insert(sent.end(), d, d + n);
    return static_cast<long>(n);
  }
  long read(uint8_t* d, std::size_t n, int) override {
    std::size_t k = 0;
    while (k < n && !replies_.empty()) {
      d[k++] = replies_.front();
      replies_.pop_front();
    }
    return static_cast<long>(k);
  }
  void flush_input() override {}
  bool set_dtr(bool) override { return true; }
  bool set_rts(bool) override { return true; }
  const std::string& name() const override { return name_; }
  Bytes sent;

 private:
  std::deque<uint8_t> replies_;
  std::string name_ = "script";
};

static BootloaderTimeouts short_timeouts() {
  BootloaderTimeouts t;
  t.autobaud_ms = t.ack_ms = t.read_ms = t.write_ms = t.go_ms = 20;
  t.resync_probe_ms = 5;
  return t;
}

static void test_exact_bytes_on_the_wire(void**) {
  {  // Write 5 bytes at 0x08001234 -> padded to 8 with 0xFF.
    ScriptPort p({0x79, 0x79, 0x79});
    Stm32Bootloader bl(p, short_timeouts());
    const uint8_t data[5] = {0x01, 0x02, 0x03, 0x04, 0x05};
    assert_int_equal(bl.write_memory(0x08001234, data, 5), BlStatus::kOk);
    const uint8_t x = 0x07 ^ 0x01 ^ 0x02 ^ 0x03 ^ 0x04 ^ 0x05 ^ 0xFF ^ 0xFF ^ 0xFF;
    const Bytes expect = {0x31, 0xCE, 0x08, 0x00, 0x12, 0x34, 0x08 ^ 0x12 ^ 0x34, 0x07, 1, 2, 3, 4, 5, 0xFF, 0xFF, 0xFF, x};
    assert_true(p.sent == expect);
  }
  {  // Extended erase of sectors 0 and 1.
    ScriptPort p({0x79, 0x79});
    Stm32Bootloader bl(p, short_timeouts());
    assert_int_equal(bl.erase_pages({0, 1}, 20), BlStatus::kOk);
    assert_true(p.sent == Bytes({0x44, 0xBB, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00}));
  }
  {  // Read 256 bytes at 0x08000000: N-1 = 0xFF, complement 0x00.
    Bytes replies = {0x79, 0x79, 0x79};
    for (int i = 0; i < 256; ++i) replies.push_back(uint8_t(i));
    ScriptPort p(replies);
    Stm32Bootloader bl(p, short_timeouts());
    uint8_t out[256];
    assert_int_equal(bl.read_memory(0x08000000, out, 256), BlStatus::kOk);
    assert_true(p.sent == Bytes({0x11, 0xEE, 0x08, 0x00, 0x00, 0x00, 0x08, 0xFF, 0x00}));
    assert_int_equal(out[255], 255);
  }
  {  // Mass erase, Go, and bad arguments refused without a byte sent.
    ScriptPort p({0x79, 0x79, 0x79, 0x79});
    Stm32Bootloader bl(p, short_timeouts());
    assert_int_equal(bl.mass_erase(20), BlStatus::kOk);
    assert_int_equal(bl.go(0x08000000), BlStatus::kOk);
    assert_true(p.sent == Bytes({0x44, 0xBB, 0xFF, 0xFF, 0x00, 0x21, 0xDE, 0x08, 0x00, 0x00, 0x00, 0x08}));
    uint8_t d[4] = {};
    assert_int_equal(bl.write_memory(0x08000002, d, 4), BlStatus::kBadArgument);
    assert_int_equal(bl.read_memory(0x08000000, d, 0), BlStatus::kBadArgument);
    assert_int_equal(p.sent.size(), 12);
  }
  {  // NACK and silence.
    ScriptPort p({0x1F});
    Stm32Bootloader bl(p, short_timeouts());
    uint16_t pid = 0;
    assert_int_equal(bl.get_id(pid), BlStatus::kNack);
    assert_int_equal(bl.get_id(pid), BlStatus::kTimeout);
  }
}

static SimConfig fast() {
  SimConfig c;
  c.erase_time_scale = 0;
  return c;
}

static void test_commands_against_the_model(void**) {
  SimBootloader dev(fast());
  SimSerialPort port(dev);
  Stm32Bootloader bl(port, short_timeouts());
  assert_int_equal(bl.sync(), BlStatus::kOk);
  assert_int_equal(bl.sync(), BlStatus::kOk);  // already synchronised: 0x7F 0x7F -> NACK
  BootloaderInfo info;
  assert_int_equal(bl.get(info), BlStatus::kOk);
  assert_int_equal(info.version, 0x31);
  assert_int_equal(info.commands.size(), 11);
  assert_true(info.supports(kCmdExtendedErase));
  assert_false(info.supports(kCmdErase));
  uint16_t pid = 0;
  assert_int_equal(bl.get_id(pid), BlStatus::kOk);
  assert_int_equal(pid, 0x413);
  Bytes data(256);
  for (int i = 0; i < 256; ++i) data[std::size_t(i)] = uint8_t(i * 7 + 3);
  assert_int_equal(bl.write_memory(0x08020000, data.data(), data.size()), BlStatus::kOk);
  Bytes back(256);
  assert_int_equal(bl.read_memory(0x08020000, back.data(), 256), BlStatus::kOk);
  assert_true(back == data);
  assert_int_equal(bl.write_memory(0x08020000, data.data(), 4), BlStatus::kNack);  // not erased
  assert_int_equal(bl.erase_pages({5}, 100), BlStatus::kOk);                         // 0x08020000 is sector 5
  assert_int_equal(dev.flash()[0x20000], 0xFF);
  assert_int_equal(bl.write_memory(0x08020000, data.data(), 4), BlStatus::kOk);
  assert_int_equal(bl.go(0x08000000), BlStatus::kOk);
  assert_true(dev.running());
}

static void test_resync_and_reset_detection(void**) {
  SimConfig c = fast();
  c.faults.drop_in_write = 1;
  c.faults.reset_in_write = 3;
  SimBootloader dev(c);
  SimSerialPort port(dev);
  Stm32Bootloader bl(port, short_timeouts());
  assert_int_equal(bl.sync(), BlStatus::kOk);
  Bytes data(64, 0x5A);
  assert_int_equal(bl.write_memory(0x08000000, data.data(), data.size()), BlStatus::kTimeout);  // lost byte
  assert_int_equal(bl.resync(), BlStatus::kOk);
  assert_int_equal(bl.write_memory(0x08000000, data.data(), data.size()), BlStatus::kOk);
  assert_int_equal(dev.flash()[63], 0x5A);
  uint16_t pid = 0;
  assert_int_equal(bl.get_id(pid), BlStatus::kOk);  // in step after the resync
  assert_int_equal(bl.write_memory(0x08000040, data.data(), data.size()), BlStatus::kTimeout);  // reset
  assert_int_equal(bl.resync(), BlStatus::kTimeout);  // a reset device ignores everything but 0x7F
  assert_int_equal(dev.counters().autobauds, 1);
  assert_int_equal(bl.sync(), BlStatus::kOk);
  assert_int_equal(dev.counters().autobauds, 2);
}

// A generated image, by hand: 20 000 bytes at 0x08000000 and 100 bytes at 0x08040010 (sector 6).
static FirmwareImage two_part_image() {
  FirmwareImage img;
  img.path = "generated";
  ImageSegment a{0x08000000, Bytes(20000)}, b{0x08040010, Bytes(100)};
  for (std::size_t i = 0; i < a.data.size(); ++i) a.data[i] = uint8_t(i * 31 + 7);
  for (std::size_t i = 0; i < b.data.size(); ++i) b.data[i] = uint8_t(0xA0 + i);
  img.segments = {a, b};
  return img;
}

static void test_plan(void**) {
  const ChipInfo& f405 = *find_chip(kPidStm32F405);
  // RM0090 table 5: 4 x 16 KiB, 64 KiB, 7 x 128 KiB = 1 MiB; sector 6 at 0x08040000.
  assert_int_equal(f405.sectors.size(), 12);
  assert_int_equal(f405.sectors[4].address, 0x08010000u);
  assert_int_equal(f405.sectors[5].address, 0x08020000u);
  assert_int_equal(f405.sectors[11].address + f405.sectors[11].size_bytes, 0x08100000u);
  const FlashPlan plan = plan_flash(f405, two_part_image(), false);
  // 20 000 bytes end at 0x08004E20: sectors 0 and 1; the second part: sector 6.
  assert_true(plan.sectors == std::vector<uint16_t>({0, 1, 6}));
  assert_int_equal(plan.erase_timeout_ms, 800 + 800 + 4000);
  // Blocks: ceil(20000 / 256) = 79 (the last one 20000 - 78 * 256 = 32 bytes), then one block of
  // 100 bytes from 0x08040010.
  assert_int_equal(plan.blocks.size(), 80);
  assert_int_equal(plan.blocks[78].data.size(), 32);
  assert_int_equal(plan.blocks[79].address, 0x08040010u);
  assert_int_equal(plan.blocks[79].data.size(), 100);
  assert_int_equal(plan.go_address, 0x08000000u);
  // An image one byte larger than the flash is refused.
  FirmwareImage big;
  big.path = "big.bin";
  big.segments = {ImageSegment{0x08000000, Bytes(1024 * 1024 + 1, 0)}};
  try {
    plan_flash(f405, big, false);
    fail_msg("accepted an image larger than the flash");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "big.bin");
  }
}

static void test_flash_image_end_to_end(void**) {
  SimConfig c = fast();
  c.initial_fill = 0x00;      // sectors not erased by the plan stay 0x00
  c.faults.nack_write = 5;    // recovered by a retry
  c.faults.drop_in_write = 9; // recovered by resync + retry
  SimBootloader dev(c);
  SimSerialPort port(dev);
  Stm32Bootloader bl(port, short_timeouts());
  const FirmwareImage img = two_part_image();
  FlashOptions opt;
  std::size_t last_verify = 0;
  const FlashResult r = flash_image(bl, img, opt, [&](const char* phase, std::size_t done, std::size_t) {
    if (std::string(phase) == "verify") last_verify = done;
  });
  assert_int_equal(r.status, FlashStatus::kOk);
  assert_int_equal(r.block_retries, 2);
  assert_int_equal(last_verify, 20000 + 100);
  assert_true(r.erased_sectors == std::vector<uint16_t>({0, 1, 6}));
  const Bytes& f = dev.flash();
  for (const ImageSegment& s : img.segments)
    assert_true(std::equal(s.data.begin(), s.data.end(), f.begin() + (s.address - 0x08000000)));
  assert_int_equal(f[20000], 0xFF);            // rest of sector 1: erased
  assert_int_equal(f[0x8000], 0x00);           // sector 2: untouched
  assert_int_equal(f[0x40000], 0xFF);          // sector 6 before the data: erased
  assert_int_equal(f[0x60000], 0x00);          // sector 7: untouched
  assert_true(dev.go_happened());
  assert_int_equal(dev.go_address(), 0x08000000u);
}

static void test_flash_image_failures(void**) {
  const FirmwareImage img = two_part_image();
  {  // wrong chip, then forced
    SimConfig c = fast();
    c.pid = 0x423;  // STM32F401xB/C, 256 KiB: sector 6 does not exist, the image does not fit
    SimBootloader dev(c);
    SimSerialPort port(dev);
    Stm32Bootloader bl(port, short_timeouts());
    FlashOptions opt;
    FlashResult r = flash_image(bl, img, opt);
    assert_int_equal(r.status, FlashStatus::kWrongChip);
    assert_int_equal(exit_code(r.status), 1);
    opt.force = true;
    r = flash_image(bl, img, opt);
    assert_int_equal(r.status, FlashStatus::kTooLarge);
    assert_int_equal(exit_code(r.status), 2);
  }
  {  // reset during the 3rd block: reported, a second run completes
    SimConfig c = fast();
    c.faults.reset_in_write = 3;
    SimBootloader dev(c);
    SimSerialPort port(dev);
    Stm32Bootloader bl(port, short_timeouts());
    FlashOptions opt;
    FlashResult r = flash_image(bl, img, opt);
    SG_ASSERT_TRUE_MSG(r.status == FlashStatus::kDeviceReset, "status %s: %s", to_string(r.status), r.message.c_str());
    assert_non_null(std::strstr(r.message.c_str(), "0x08000200"));
    assert_false(dev.go_happened());
    r = flash_image(bl, img, opt);
    assert_int_equal(r.status, FlashStatus::kOk);
  }
  {  // a device that corrupts what it stores: the read-back catches it
    SimBootloader dev(fast());
    SimSerialPort port(dev);
    Stm32Bootloader bl(port, short_timeouts());
    FlashOptions opt;
    opt.go = false;
    assert_int_equal(flash_image(bl, img, opt).status, FlashStatus::kOk);
    dev.flash()[0x1234] ^= 0x01;
    opt.verify_only = true;
    const FlashResult r = flash_image(bl, img, opt);
    assert_int_equal(r.status, FlashStatus::kVerifyMismatch);
    assert_non_null(std::strstr(r.message.c_str(), "0x08001234"));
  }
  {  // nothing connected
    ScriptPort silent({});
    Stm32Bootloader bl(silent, short_timeouts());
    assert_int_equal(flash_image(bl, img, FlashOptions{}).status, FlashStatus::kNoAnswer);
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_exact_bytes_on_the_wire),
      cmocka_unit_test(test_commands_against_the_model),
      cmocka_unit_test(test_resync_and_reset_detection),
      cmocka_unit_test(test_plan),
      cmocka_unit_test(test_flash_image_end_to_end),
      cmocka_unit_test(test_flash_image_failures),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
