// Tests for can/slcan_bus: the real libserialport (through softgrasp_serial) on a
// pseudo-terminal, with a simulated SLCAN adapter on the pty's master side that behaves like a
// Lawicel/CANable adapter (Lawicel ASCII protocol, docs/can.md): CR for an accepted command, BEL
// for a refused one (S while open, O before S, C while closed, t while closed), "z\r" after a
// transmitted frame, received frames as "tIIILDD..\r" lines. The suite re-executes itself under
// tests/support's sg-pty-ns (libserialport refuses ptys otherwise: see serial_pty/README.md).
#include "sg_test.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/slcan_bus.hpp"
#include "softgrasp/serial/serial_port.hpp"
#include "softgrasp/common/error.hpp"
extern "C" {
#include "softgrasp_fw/slcan.h"
}

using namespace softgrasp;

namespace {

// The adapter: a thread answering on the pty master.
class FakeAdapter {
 public:
  bool refuse_bitrate = false;  // answer BEL to S
  bool silent = false;          // answer nothing at all

  FakeAdapter() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master_);
    unlockpt(master_);
    slave_ = ptsname(master_);
    // Raw mode on the slave before anyone opens it, so nothing is echoed or translated.
    const int s = open(slave_.c_str(), O_RDWR | O_NOCTTY);
    termios t{};
    tcgetattr(s, &t);
    cfmakeraw(&t);
    tcsetattr(s, TCSANOW, &t);
    hold_ = s;  // keep the slave side alive: a pty master sees EIO while no slave is open
    th_ = std::thread([this] { loop(); });
  }
  ~FakeAdapter() {
    stop_ = true;
    th_.join();
    close(hold_);
    close(master_);
  }
  const std::string& device() const { return slave_; }
  void emit(const std::string& bytes) {
    std::lock_guard<std::mutex> l(mu_);
    (void)!write(master_, bytes.data(), bytes.size());
  }
  std::vector<std::string> commands() {
    std::lock_guard<std::mutex> l(mu_);
    return commands_;
  }
  std::vector<CanFrame> transmitted() {
    std::lock_guard<std::mutex> l(mu_);
    return tx_;
  }
  bool is_open() {
    std::lock_guard<std::mutex> l(mu_);
    return open_;
  }
  int bitrate_code() {
    std::lock_guard<std::mutex> l(mu_);
    return code_;
  }
  // Waits (bounded) until n commands were seen.
  bool wait_commands(size_t n, int timeout_ms = 3000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      if (commands().size() >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }

 private:
  void answer(const std::string& cmd) {
    std::string reply;
    if (cmd.empty()) {
      reply = "\r";
    } else if (cmd == "C") {
      reply = open_ ? "\r" : "\a";
      open_ = false;
    } else if (cmd[0] == 'S' && cmd.size() == 2) {
      const int c = cmd[1] - '0';
      if (refuse_bitrate || open_ || c < 0 || c > 8) {
        reply = "\a";
      } else {
        code_ = c;
        reply = "\r";
      }
    } else if (cmd == "O") {
      reply = (open_ || code_ < 0) ? "\a" : "\r";
      if (code_ >= 0) open_ = true;
    } else if (cmd[0] == 't') {
      CanFrame f{};
      if (open_ && sg_slcan_decode(cmd.data(), cmd.size(), &f)) {
        tx_.push_back(f);
        reply = "z\r";
      } else {
        reply = "\a";
      }
    } else {
      reply = "\a";
    }
    if (!silent) (void)!write(master_, reply.data(), reply.size());
  }
  void loop() {
    std::string line;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 10) <= 0 || !(p.revents & POLLIN)) continue;
      char buf[256];
      const ssize_t n = read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      std::lock_guard<std::mutex> l(mu_);
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] == '\r') {
          commands_.push_back(line);
          answer(line);
          line.clear();
        } else {
          line += buf[i];
        }
      }
    }
  }

  int master_ = -1, hold_ = -1;
  std::string slave_;
  std::thread th_;
  std::atomic<bool> stop_{false};
  std::mutex mu_;
  std::vector<std::string> commands_;
  std::vector<CanFrame> tx_;
  bool open_ = false;
  int code_ = -1;
};

bool in_pty_ns() { return getenv("SG_PTY_NS") != nullptr; }

void need_pty_ns() {
  if (!in_pty_ns()) {
    print_message("skipped: not inside tests/support's sg-pty-ns (it could not be started: needs root for unshare/mount)\n");
    skip();
  }
}

}  // namespace

static void opens_with_c_s_o_and_moves_frames_both_ways(void** /*state*/) {
  need_pty_ns();
  FakeAdapter ad;
  auto bus = open_can_bus("slcan:" + ad.device() + "@500000");
  const std::vector<std::string> want = {"", "", "C", "S6", "O"};  // 500 kbit/s = S6
  assert_true(ad.commands() == want);
  assert_true(ad.is_open());
  assert_int_equal(ad.bitrate_code(), 6);
  // host -> adapter
  CanFrame f{};
  const sg_msg_command_t c{SG_MODE_GRASP, 7, 42, 0, 0, SG_HOLD_FORCE};
  sg_pack_command(&c, &f);
  assert_int_equal(static_cast<int>(bus->send(f, 200)), static_cast<int>(CanStatus::kOk));
  assert_true(ad.wait_commands(want.size() + 1));
  const auto tx = ad.transmitted();
  assert_int_equal(tx.size(), 1);
  sg_msg_command_t back{};
  assert_true(sg_unpack_command(&tx[0], &back));
  assert_int_equal(back.mode, SG_MODE_GRASP);
  assert_int_equal(back.seq, 42);
  // adapter -> host: a HAND_HB line split over two writes (a partial line across reads), the
  // "z\r" ack of the transmit before it is consumed silently.
  ad.emit("t18140");
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  ad.emit("7030000\r");
  CanFrame got{};
  assert_int_equal(static_cast<int>(bus->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(got.id, SG_ID_HAND_HB);
  assert_int_equal(got.dlc, 4);
  assert_int_equal(got.data[0], 0x07);
  assert_int_equal(got.data[1], 0x03);
  // A line with the adapter's 4-digit timestamp (Z1) still decodes.
  ad.emit("t1802AB12EA60\r");
  assert_int_equal(static_cast<int>(bus->receive(got, 2000)), static_cast<int>(CanStatus::kOk));
  assert_int_equal(got.id, 0x180);
  assert_int_equal(got.dlc, 2);
  assert_int_equal(got.data[1], 0x12);
  // Malformed and unsupported lines and a BEL: counted, never fatal; the next frame arrives.
  ad.emit("T1234567820102\rxyz\r\at12G0\rr1230\rt10122A00\r");
  int malformed = 0;
  for (int k = 0; k < 10; ++k) {
    const CanStatus s = bus->receive(got, 2000);
    if (s == CanStatus::kOk) break;
    assert_int_equal(static_cast<int>(s), static_cast<int>(CanStatus::kMalformed));
    ++malformed;
  }
  assert_int_equal(malformed, 4);
  assert_int_equal(got.id, SG_ID_HOST_HB);
  assert_int_equal(got.data[0], 0x2A);
  const CanBusStats st = bus->stats();
  assert_int_equal(st.rx_frames, 3);
  assert_int_equal(st.rx_unsupported, 2);  // T and r
  assert_int_equal(st.rx_malformed, 2);    // xyz, t12G0
  assert_int_equal(st.adapter_errors, 1);
  assert_int_equal(st.tx_frames, 1);
  assert_int_equal(static_cast<int>(bus->receive(got, 50)), static_cast<int>(CanStatus::kTimeout));
  const size_t before_close = ad.commands().size();
  bus.reset();  // closing the bus closes the channel
  assert_true(ad.wait_commands(before_close + 1));
  assert_string_equal(ad.commands().back().c_str(), "C");
  assert_false(ad.is_open());
}

static void default_bitrate_is_the_hand_bus(void** /*state*/) {
  need_pty_ns();
  FakeAdapter ad;
  auto bus = open_can_bus("slcan:" + ad.device());
  assert_int_equal(ad.bitrate_code(), 8);  // 1 Mbit/s, SG_CAN_BITRATE_BPS
}

static void a_refused_bitrate_is_an_input_error(void** /*state*/) {
  need_pty_ns();
  FakeAdapter ad;
  ad.refuse_bitrate = true;
  const std::string url = "slcan:" + ad.device() + "@125000";
  try {
    open_can_bus(url);
    fail_msg("opened although the adapter refused S4");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == url, "field %s", e.field().c_str());
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("refused 'S4'") != std::string::npos, "%s", e.what());
  }
}

static void a_silent_device_is_an_input_error(void** /*state*/) {
  need_pty_ns();
  FakeAdapter ad;
  ad.silent = true;
  try {
    open_can_bus("slcan:" + ad.device());
    fail_msg("opened a device that never answers");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("no answer from an SLCAN adapter") != std::string::npos, "%s", e.what());
  }
}

// The SLCAN text toward the host at the hand's nominal traffic, by hand from the protocol's
// rates and DLCs (hand_protocol.h), 10 bits a character: frames the host receives as 6 + 2 DLC
// characters - F/T requests 750/s (DLC 0: 60 bits), responses 750/s of DLC 8 (220) and 750/s of
// DLC 6 (180), HAND_HB 10/s (140), STATUS 50/s (220), telemetry 150/s each of DLC 8, 8, 6 -
// 450 400 bit/s; and "z" CR (20 bits) for each of the 713 frames/s the host sends (COMMAND 100,
// SP_POINT 300, SP_DIR 300, GAINS 3, HOST_HB 10): 14 260. In all 464 660 bit/s.
static void a_uart_adapter_at_115200_is_warned_a_usb_one_not(void** /*state*/) {
  SG_ASSERT_NEAR(slcan_nominal_rx_bps(), 464660.0, 1e-6);
  SerialPortInfo uart;
  uart.name = "/dev/ttyS1";
  uart.transport = "native";
  const std::string w = slcan_capacity_warning(uart, 115200);
  SG_ASSERT_TRUE_MSG(w.find("/dev/ttyS1") != std::string::npos && w.find("25 %") != std::string::npos && w.find("465 kbit/s") != std::string::npos,
                     "warning: %s", w.c_str());
  assert_string_equal(slcan_capacity_warning(uart, 921600).c_str(), "");  // fast enough
  SerialPortInfo usb = uart;
  usb.transport = "usb";
  usb.usb_vid = 0x1d50;
  assert_string_equal(slcan_capacity_warning(usb, 115200).c_str(), "");
}

int main(int argc, char** argv) {
  if (!in_pty_ns() && argc >= 1) {
    const std::string ns = std::string(SOFTGRASP_BUILD_DIR) + "/tests/support/sg-pty-ns";
    if (access(ns.c_str(), X_OK) == 0 && geteuid() == 0) {
      std::vector<char*> a = {const_cast<char*>(ns.c_str()), const_cast<char*>("--")};
      for (int i = 0; i < argc; ++i) a.push_back(argv[i]);
      a.push_back(nullptr);
      execv(ns.c_str(), a.data());
    }
    // Could not enter the namespace: the cases skip and say why.
  }
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(opens_with_c_s_o_and_moves_frames_both_ways),
      cmocka_unit_test(default_bitrate_is_the_hand_bus),
      cmocka_unit_test(a_refused_bitrate_is_an_input_error),
      cmocka_unit_test(a_silent_device_is_an_input_error),
      cmocka_unit_test(a_uart_adapter_at_115200_is_warned_a_usb_one_not),
  };
  return cmocka_run_group_tests_name("can/slcan_bus", tests, nullptr, nullptr);
}
