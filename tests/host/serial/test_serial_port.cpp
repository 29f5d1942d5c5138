// serial_port.hpp over the real libserialport, on a pseudo-terminal made by this test: the suite
// re-runs itself inside sg-pty-ns (tests/support/serial_pty) with the pty also presented as a
// USB adapter /dev/ttyACM7 (0483:5740, as an STM32 virtual COM port), then lists, opens at 8E1
// and 1 Mbit/s, moves bytes both ways and checks the timeouts and errors.
#include "sg_test.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "softgrasp/common/error.hpp"
#include "softgrasp/serial/serial_port.hpp"
#include "support/serial_pty/pty_harness.hpp"

using namespace softgrasp;

static int g_master = -1;
static std::string g_slave;

static void test_list_shows_usb_ids(void**) {
  bool found = false;
  for (const SerialPortInfo& p : list_serial_ports()) {
    if (p.name != "/dev/ttyACM7") continue;
    found = true;
    assert_string_equal(p.transport.c_str(), "usb");
    assert_int_equal(p.usb_vid, 0x0483);
    assert_int_equal(p.usb_pid, 0x5740);
    assert_string_equal(p.usb_serial.c_str(), "SG0001");
    SG_ASSERT_TRUE_MSG(p.description.find("STM32 Virtual ComPort") != std::string::npos, "description '%s'", p.description.c_str());
  }
  assert_true(found);
  const SerialPortInfo pts = serial_port_info(g_slave);
  assert_string_equal(pts.transport.c_str(), "native");
  assert_int_equal(pts.usb_vid, -1);
}

// struct termios2 as the kernel has it: c_ospeed is the 11th 32-bit word (offset 40).
static unsigned output_speed(int fd) {
  unsigned t2[11] = {};
  if (ioctl(fd, 0x802C542Aul, t2) != 0) return 0;  // TCGETS2
  return t2[10];
}

static void test_open_8e1_and_move_bytes(void**) {
  SerialSettings s;
  s.baud = 1000000;
  s.parity = Parity::kEven;
  auto port = open_serial_port("/dev/ttyACM7", s);
  assert_string_equal(port->name().c_str(), "/dev/ttyACM7");
  // What the port was set to, read through a second descriptor of the same tty.
  const int fd = open(g_slave.c_str(), O_RDWR | O_NOCTTY);
  assert_true(fd >= 0);
  termios t{};
  assert_int_equal(tcgetattr(fd, &t), 0);
  assert_true((t.c_cflag & CSIZE) == CS8);
  assert_true(t.c_cflag & PARENB);
  assert_false(t.c_cflag & PARODD);
  assert_false(t.c_cflag & CSTOPB);
  assert_false(t.c_lflag & (ICANON | ECHO));  // raw
  assert_int_equal(output_speed(fd), 1000000);
  close(fd);

  const uint8_t hello[5] = {'h', 'e', 'l', 'l', 'o'};
  assert_int_equal(port->write(hello, 5, 500), 5);
  char got[8] = {};
  std::size_t n = 0;
  for (int i = 0; i < 100 && n < 5; ++i) {
    const ssize_t r = read(g_master, got + n, 5 - n);
    if (r > 0) n += std::size_t(r);
  }
  assert_int_equal(n, 5);
  assert_memory_equal(got, "hello", 5);
  const uint8_t back[4] = {0x79, 0x1F, 0x00, 0xFF};  // binary, incl. 0x00 and 0xFF
  assert_int_equal(write(g_master, back, 4), 4);
  uint8_t in[8] = {};
  assert_int_equal(port->read(in, 4, 1000), 4);
  assert_memory_equal(in, back, 4);
  // Nothing waiting: read returns 0 after its timeout, never blocks beyond it.
  assert_int_equal(port->read(in, 1, 30), 0);
  assert_int_equal(port->read(in, 1, 0), 0);
  // flush_input drops what is waiting.
  assert_int_equal(write(g_master, back, 4), 4);
  usleep(20000);
  port->flush_input();
  assert_int_equal(port->read(in, 4, 30), 0);
  assert_true(port->set_dtr(false));
  assert_true(port->set_rts(true));
}

static void test_8n1_and_errors(void**) {
  SerialSettings s;  // 115200 8N1 (the SLCAN default)
  auto port = open_serial_port(g_slave, s);
  const int fd = open(g_slave.c_str(), O_RDWR | O_NOCTTY);
  termios t{};
  assert_int_equal(tcgetattr(fd, &t), 0);
  assert_false(t.c_cflag & PARENB);
  assert_int_equal(output_speed(fd), 115200);
  close(fd);
  port.reset();
  try {
    open_serial_port("/dev/ttyNOPE9", s);
    fail_msg("opened a port that does not exist");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "/dev/ttyNOPE9");
    assert_non_null(strstr(e.what(), "no such serial port"));
  }
  s.data_bits = 9;
  try {
    open_serial_port(g_slave, s);
    fail_msg("accepted 9 data bits");
  } catch (const InputError& e) {
    assert_non_null(strstr(e.what(), "data bits"));
  }
}

// An adapter unplugged mid-read: the tty hangs up and reads end-of-file at once. read() must say
// so (-1, "hung up") instead of taking end-of-file for "nothing yet" until its timeout (a
// mid-erase unplug spun softgrasp-flash at full CPU for the 28 s of its erase timeout).
static void test_hangup_is_an_error_at_once(void**) {
  // A second pty, made before the namespace (grantpt fails inside it), slave not held open.
  const int master = std::atoi(std::getenv("SG_TEST_PTY2_MASTER"));
  const std::string slave = std::getenv("SG_TEST_PTY2_SLAVE");
  auto port = open_serial_port(slave, SerialSettings{});
  const uint8_t ping = 0x7F;
  assert_int_equal(port->write(&ping, 1, 500), 1);
  close(master);  // the adapter is gone
  uint8_t in[4];
  const int timeout_ms = 60000;
  const auto t0 = std::chrono::steady_clock::now();
  const long r = port->read(in, sizeof in, timeout_ms);
  const double waited_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  assert_int_equal(r, -1);
  SG_ASSERT_TRUE_MSG(port->last_error().find("hung up") != std::string::npos, "last_error '%s'", port->last_error().c_str());
  // Not a speed goal: the read did not sit out the timeout it was given.
  SG_ASSERT_TRUE_MSG(waited_ms < timeout_ms / 2, "read returned after %.0f ms of its %d ms timeout", waited_ms, timeout_ms);
  assert_int_equal(port->read(in, 1, 0), -1);  // a non-blocking read sees it too
  assert_true(port->write(&ping, 1, 100) < 1);
}

// A peer that reads nothing: a write with timeout 0 takes what fits and returns (libserialport's
// blocking write would wait forever with 0). SIGALRM ends the suite (a failure, not a hang) if
// it blocks; the pty's buffer (a few kB) cannot take 1 MiB, so fewer bytes are written.
static void a_write_with_timeout_zero_never_blocks(void**) {
  auto port = open_serial_port(g_slave, SerialSettings{});
  std::vector<uint8_t> big(1 << 20, 0x55);
  alarm(20);
  const long w = port->write(big.data(), big.size(), 0);
  alarm(0);
  assert_true(w >= 0);
  assert_true(w < static_cast<long>(big.size()));
  uint8_t sink[4096];
  while (read(g_master, sink, sizeof sink) > 0) {
  }  // drain what was written
}

int main(int argc, char** argv) {
  if (!sg_pty::inside_ns()) {
    // The pty is made before entering the namespace, so that sg-pty-ns can alias it; the master
    // descriptor is inherited across the exec.
    g_master = posix_openpt(O_RDWR | O_NOCTTY);
    if (g_master < 0 || grantpt(g_master) != 0 || unlockpt(g_master) != 0) return 1;
    const std::string slave = ptsname(g_master);
    // Keep one slave descriptor open (raw) for the suite's lifetime: no hang-up between opens.
    const int keep = open(slave.c_str(), O_RDWR | O_NOCTTY);
    termios t{};
    tcgetattr(keep, &t);
    cfmakeraw(&t);
    tcsetattr(keep, TCSANOW, &t);
    setenv("SG_TEST_PTY_MASTER", std::to_string(g_master).c_str(), 1);
    setenv("SG_TEST_PTY_SLAVE", slave.c_str(), 1);
    const int master2 = posix_openpt(O_RDWR | O_NOCTTY);
    if (master2 < 0 || grantpt(master2) != 0 || unlockpt(master2) != 0) return 1;
    setenv("SG_TEST_PTY2_MASTER", std::to_string(master2).c_str(), 1);
    setenv("SG_TEST_PTY2_SLAVE", ptsname(master2), 1);
    sg_pty::reexec_inside(argc, argv, {"--usb", "ttyACM7=" + slave + ",0483:5740,STMicroelectronics,STM32 Virtual ComPort,SG0001"});
    std::fprintf(stderr, "cannot run %s\n", sg_pty::ns_tool().c_str());
    return 1;
  }
  g_master = std::atoi(std::getenv("SG_TEST_PTY_MASTER"));
  g_slave = std::getenv("SG_TEST_PTY_SLAVE");
  const int fl = fcntl(g_master, F_GETFL);
  fcntl(g_master, F_SETFL, fl | O_NONBLOCK);
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_list_shows_usb_ids),
      cmocka_unit_test(test_open_8e1_and_move_bytes),
      cmocka_unit_test(test_8n1_and_errors),
      cmocka_unit_test(test_hangup_is_an_error_at_once),
      cmocka_unit_test(a_write_with_timeout_zero_never_blocks),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
