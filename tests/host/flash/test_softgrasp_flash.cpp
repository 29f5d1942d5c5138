// softgrasp-flash, the real binary with the real libserialport, over a pseudo-terminal against
// softgrasp-sim-bootloader (tests/support/serial_pty). The simulated flash is dumped to a file
// and compared byte by byte with the image the test wrote; exit codes 0 / 1 / 2 as documented.
#include "sg_test.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "support/serial_pty/pty_harness.hpp"

using Bytes = std::vector<uint8_t>;

static const std::string kBin = std::string(SOFTGRASP_BIN_DIR);

static std::string scratch() {
  static std::string dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/softgrasp-flash-XXXXXX";
    dir = mkdtemp(tmpl);
  }
  return dir;
}

static std::string write_file(const std::string& name, const Bytes& b) {
  const std::string p = scratch() + "/" + name;
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return p;
}

static Bytes read_file(const std::string& p) {
  const std::string s = sg_pty::slurp(p);
  return Bytes(s.begin(), s.end());
}

// A generated image: 40 000 bytes (sectors 0..2 of an STM32F405), a pattern with no period.
static Bytes generated_image() {
  Bytes b(40000);
  uint32_t x = 12345;
  for (auto& v : b) {
    x = x * 1103515245u + 12345u;
    v = uint8_t(x >> 16);
  }
  return b;
}

struct Sim {
  sg_pty::Device dev;
  std::string dump;
  ~Sim() { sg_pty::stop(dev.pid); }
};

static void start_sim(Sim& s, const std::vector<std::string>& extra) {
  s.dump = scratch() + "/flash.dump";
  std::remove(s.dump.c_str());
  std::vector<std::string> argv = {kBin + "/softgrasp-sim-bootloader", "--erase-scale", "0.001", "--dump", s.dump};
  argv.insert(argv.end(), extra.begin(), extra.end());
  s.dev = sg_pty::start_device(argv, scratch() + "/sim.stderr");
  SG_ASSERT_TRUE_MSG(s.dev.pid > 0 && !s.dev.pty.empty(), "simulator did not start: %s", sg_pty::slurp(scratch() + "/sim.stderr").c_str());
}

static sg_pty::Run flash(const Sim& s, const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv = {sg_pty::ns_tool(), "--", kBin + "/softgrasp-flash", "--port", s.dev.pty, "--baud", "115200"};
  argv.insert(argv.end(), args.begin(), args.end());
  return sg_pty::run(argv, scratch(), 30.0, env);
}

// Stops the simulator (it dumps its flash at exit) and returns the dump.
static Bytes final_flash(Sim& s) {
  assert_int_equal(sg_pty::stop(s.dev.pid), 0);
  s.dev.pid = -1;
  return read_file(s.dump);
}

static void expect_flash_holds(const Bytes& flash, const Bytes& image, std::size_t erased_to, uint8_t rest) {
  SG_ASSERT_TRUE_MSG(flash.size() >= erased_to, "dump of %zu bytes", flash.size());
  assert_true(std::equal(image.begin(), image.end(), flash.begin()));
  for (std::size_t i = image.size(); i < erased_to; ++i)
    SG_ASSERT_TRUE_MSG(flash[i] == 0xFF, "byte 0x%zx = 0x%02x, expected erased", i, flash[i]);
  for (std::size_t i = erased_to; i < flash.size(); ++i)
    SG_ASSERT_TRUE_MSG(flash[i] == rest, "byte 0x%zx = 0x%02x, expected untouched 0x%02x", i, flash[i], rest);
}

static void test_full_flash_generated_image(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {"--fill", "0"});  // so that the sectors not erased show
  const sg_pty::Run r = flash(s, {path});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  assert_non_null(strstr(r.out.c_str(), "erased sectors: 0 1 2;"));
  // 40 000 bytes end in sector 2 (0x08008000..0x0800BFFF, RM0090): erased to 0xC000, 0x00 beyond.
  expect_flash_holds(final_flash(s), img, 0xC000, 0x00);
}

static void test_full_flash_built_firmware(void**) {
  const std::string dir = std::string(SOFTGRASP_BUILD_DIR) + "/firmware/softgrasp-stm32f4.";
  if (access((dir + "hex").c_str(), R_OK) != 0) {
    std::printf("[  SKIPPED ] %shex not built (make firmware)\n", dir.c_str());
    skip();
  }
  const Bytes bin = read_file(dir + "bin");
  Sim s;
  start_sim(s, {"--exit-after-go"});
  const sg_pty::Run r = flash(s, {dir + "hex"});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  // The simulator exits by itself after Go, having dumped its flash.
  assert_int_equal(sg_pty::wait_bounded(s.dev.pid, 5.0), 0);
  s.dev.pid = -1;
  const Bytes f = read_file(s.dump);
  assert_true(std::equal(bin.begin(), bin.end(), f.begin()));
  assert_non_null(strstr(sg_pty::slurp(scratch() + "/sim.stderr").c_str(), "Go 0x08000000"));
}

static void test_wrong_chip_refused_then_forced(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {"--pid", "0x423"});
  sg_pty::Run r = flash(s, {path});
  assert_int_equal(r.code, 1);
  assert_non_null(strstr(r.err.c_str(), "STM32F401xB/C (product id 0x423)"));
  assert_non_null(strstr(r.err.c_str(), "--force"));
  r = flash(s, {"--force", "--no-go", path});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const Bytes f = final_flash(s);
  assert_int_equal(f.size(), 256 * 1024);
  assert_true(std::equal(img.begin(), img.end(), f.begin()));
}

static void test_nack_and_lost_byte_recovered(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {"--nack-write", "3", "--drop-in-write", "7"});
  const sg_pty::Run r = flash(s, {path});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  assert_non_null(strstr(r.out.c_str(), "retried blocks: 2"));
  expect_flash_holds(final_flash(s), img, 1024 * 1024, 0xFF);
  // The same NACK with --retries 0: the block is not retried and the run fails (exit 1).
  Sim t;
  start_sim(t, {"--nack-write", "3"});
  const sg_pty::Run q = flash(t, {"--retries", "0", path});
  SG_ASSERT_TRUE_MSG(q.code == 1, "exit %d: %s", q.code, q.err.c_str());
  assert_non_null(strstr(q.err.c_str(), "NACK"));
}

static void test_reset_mid_write_detected_then_second_run(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {"--reset-in-write", "5"});
  sg_pty::Run r = flash(s, {path});
  assert_int_equal(r.code, 1);
  // The 5th block starts at 4 x 256 = 0x400.
  assert_non_null(strstr(r.err.c_str(), "reset during the write at 0x08000400"));
  assert_non_null(strstr(r.err.c_str(), "run softgrasp-flash again"));
  r = flash(s, {path});
  SG_ASSERT_TRUE_MSG(r.code == 0, "second run: exit %d: %s", r.code, r.err.c_str());
  expect_flash_holds(final_flash(s), img, 1024 * 1024, 0xFF);
}

static void test_bad_input_exit_2(void**) {
  Sim s;
  start_sim(s, {});
  // One 256-byte block more than the 1 MiB flash.
  const std::string big = write_file("big.bin", Bytes(1024 * 1024 + 256, 0x11));
  sg_pty::Run r = flash(s, {big});
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "1048832 bytes"));
  assert_non_null(strstr(r.err.c_str(), "1024 KiB flash"));
  // A HEX whose 2nd record has a wrong checksum.
  const std::string hex = ":020000040800F2\n:0400000001020304F3\n:00000001FF\n";
  const std::string bad = write_file("bad.hex", Bytes(hex.begin(), hex.end()));
  r = flash(s, {bad});
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "bad.hex: line 2: checksum 0xF3 is wrong"));
  r = flash(s, {scratch() + "/missing.elf"});
  assert_int_equal(r.code, 2);
  r = flash(s, {"--boot-seq", "sideways", big});
  assert_int_equal(r.code, 2);
  // --base is for raw images: with a HEX (its own addresses) it is refused, not ignored.
  const std::string good_hex = ":020000040800F2\n:0400000001020304F2\n:00000001FF\n";
  const std::string ghex = write_file("good.hex", Bytes(good_hex.begin(), good_hex.end()));
  r = flash(s, {"--base", "0x08004000", ghex});
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "--base"));
  assert_non_null(strstr(r.err.c_str(), "good.hex is Intel HEX"));
  r = flash(s, {"--timeout-ms", "0", ghex});
  assert_int_equal(r.code, 2);
  r = flash(s, {"--retries", "-1", ghex});
  assert_int_equal(r.code, 2);
  // Above what the ROM bootloader autobauds (AN2606: 1200..115200 bit/s): refused, naming why.
  r = sg_pty::run({sg_pty::ns_tool(), "--", kBin + "/softgrasp-flash", "--port", s.dev.pty, "--baud", "4000000", ghex}, scratch(), 30.0, {});
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "--baud"));
  assert_non_null(strstr(r.err.c_str(), "115200"));
  // Nothing of this reached the device: its flash is still erased.
  const Bytes f = final_flash(s);
  assert_int_equal(std::count(f.begin(), f.end(), uint8_t(0xFF)), 1024 * 1024);
}

static void test_no_answer_and_boot_sequence(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {});
  const std::string log = scratch() + "/modem.log";
  std::remove(log.c_str());
  const sg_pty::Run r = flash(s, {"--boot-seq", "dtr-rts", "--no-go", path}, {"SG_PTY_MODEM_LOG=" + log});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  // Each line is the modem state after one ioctl (libserialport re-applies both lines on every
  // setting, so repeats are folded). Open (both on) with BOOT0 = RTS up and NRST = DTR asserted,
  // NRST released, and after the flash BOOT0 down and a reset pulse (--no-go) to boot the application.
  std::istringstream lines(sg_pty::slurp(log));
  std::string line, seq, prev;
  while (std::getline(lines, line))
    if (line != prev) {
      seq += line + "\n";
      prev = line;
    }
  assert_string_equal(seq.c_str(), "DTR=1 RTS=1\nDTR=0 RTS=1\nDTR=0 RTS=0\nDTR=1 RTS=0\nDTR=0 RTS=0\n");
  expect_flash_holds(final_flash(s), img, 1024 * 1024, 0xFF);

  // A pty nobody answers on: exit 1, "no answer".
  int master = posix_openpt(O_RDWR | O_NOCTTY);
  assert_true(master >= 0 && grantpt(master) == 0 && unlockpt(master) == 0);
  const std::string slave = ptsname(master);
  const sg_pty::Run q = sg_pty::run(
      {sg_pty::ns_tool(), "--", kBin + "/softgrasp-flash", "--autobaud-timeout-ms", "50", "--port", slave, path}, scratch(), 30.0);
  close(master);
  assert_int_equal(q.code, 1);
  assert_non_null(strstr(q.err.c_str(), "no answer"));
}

static void test_list_shows_usb_adapter(void**) {
  Sim s;
  start_sim(s, {});
  const sg_pty::Run r = sg_pty::run({sg_pty::ns_tool(), "--usb", "ttyUSB3=" + s.dev.pty + ",0403:6001,FTDI,FT232R USB UART,A9B8C7", "--",
                                     kBin + "/softgrasp-flash", "--list"},
                                    scratch(), 30.0);
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(strstr(r.out.c_str(), "/dev/ttyUSB3") && strstr(r.out.c_str(), "usb 0403:6001") &&
                         strstr(r.out.c_str(), "FT232R USB UART") && strstr(r.out.c_str(), "A9B8C7"),
                     "--list printed:\n%s", r.out.c_str());
}

// The adapter unplugged while a mass erase runs (its deadline: 32 s + the 2 s margin): the port
// hangs up and the run ends at once with the reason, not after the deadline at full CPU.
static void test_adapter_unplugged_mid_erase_fails_at_once(void**) {
  const std::string path = write_file("gen.bin", generated_image());
  Sim s;
  start_sim(s, {"--hangup-in-erase", "1"});
  const auto t0 = std::chrono::steady_clock::now();
  const sg_pty::Run r = flash(s, {"--mass-erase", path});
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SG_ASSERT_TRUE_MSG(r.code == 1, "exit %d: %s", r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(strstr(r.err.c_str(), "mass erase") && strstr(r.err.c_str(), "hung up"), "stderr: %s", r.err.c_str());
  // A bound on a hang, not a speed goal: well inside the 34 s erase deadline.
  SG_ASSERT_TRUE_MSG(took_s < 15.0, "softgrasp-flash took %.1f s", took_s);
  assert_int_equal(sg_pty::wait_bounded(s.dev.pid, 5.0), 0);  // the simulator ended with its pty
  s.dev.pid = -1;
}

// A NACKed erase is sent again (as a block is); with --retries 0 it is not, and the run fails.
static void test_nacked_erase_retried(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {"--nack-erase", "1", "--fill", "0"});
  const sg_pty::Run r = flash(s, {path});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(strstr(r.out.c_str(), "erase retries: 1;"), "stdout: %s", r.out.c_str());
  expect_flash_holds(final_flash(s), img, 0xC000, 0x00);
  Sim t;
  start_sim(t, {"--nack-erase", "1"});
  const sg_pty::Run q = flash(t, {"--retries", "0", path});
  SG_ASSERT_TRUE_MSG(q.code == 1, "exit %d: %s", q.code, q.err.c_str());
  SG_ASSERT_TRUE_MSG(strstr(q.err.c_str(), "erase of sectors failed 1 times (NACK)"), "stderr: %s", q.err.c_str());
}

// One byte corrupted on the line during the read-back (the 2nd Read Memory): read again, it
// matches, the flash is fine. A flash that really differs (an image verified against another)
// reads back the same wrong bytes twice: a verify mismatch naming the address.
static void test_read_back_corruption_read_again(void**) {
  const Bytes img = generated_image();
  const std::string path = write_file("gen.bin", img);
  Sim s;
  start_sim(s, {"--corrupt-in-read", "2"});
  sg_pty::Run r = flash(s, {path});
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(strstr(r.out.c_str(), "blocks read again: 1"), "stdout: %s", r.out.c_str());
  Bytes other = img;
  other[256 + 17] ^= 0x01;  // block 2, byte 17
  const std::string other_path = write_file("other.bin", other);
  r = flash(s, {"--verify-only", other_path});
  SG_ASSERT_TRUE_MSG(r.code == 1, "exit %d: %s", r.code, r.err.c_str());
  char want[96];
  std::snprintf(want, sizeof want, "verify failed at 0x%08X: expected 0x%02X, read back 0x%02X twice", 0x08000000u + 256 + 17, other[256 + 17], img[256 + 17]);
  SG_ASSERT_TRUE_MSG(strstr(r.err.c_str(), want), "stderr: %s\nwanted: %s", r.err.c_str(), want);
  expect_flash_holds(final_flash(s), img, 1024 * 1024, 0xFF);
}

int main() {
  signal(SIGPIPE, SIG_IGN);
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_full_flash_generated_image),
      cmocka_unit_test(test_full_flash_built_firmware),
      cmocka_unit_test(test_wrong_chip_refused_then_forced),
      cmocka_unit_test(test_nack_and_lost_byte_recovered),
      cmocka_unit_test(test_reset_mid_write_detected_then_second_run),
      cmocka_unit_test(test_bad_input_exit_2),
      cmocka_unit_test(test_no_answer_and_boot_sequence),
      cmocka_unit_test(test_list_shows_usb_adapter),
      cmocka_unit_test(test_adapter_unplugged_mid_erase_fails_at_once),
      cmocka_unit_test(test_nacked_erase_retried),
      cmocka_unit_test(test_read_back_corruption_read_again),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
