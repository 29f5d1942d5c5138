// serial_port.hpp over libserialport 0.1.1 (sigrok). Every blocking call takes the caller's
// timeout (poll() with a millisecond bound, sp_blocking_write), so nothing here can hang, and a
// hang-up is an error at once.
#include "softgrasp/serial/serial_port.hpp"

#include <libserialport.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>

#include "softgrasp/common/error.hpp"

namespace softgrasp {
namespace {

std::string last_sp_error() {
  char* msg = sp_last_error_message();
  std::string s = msg ? msg : "unknown error";
  sp_free_error_message(msg);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string c_str_or_empty(const char* s) { return s ? std::string(s) : std::string(); }

SerialPortInfo info_of(const sp_port* p) {
  SerialPortInfo info;
  info.name = c_str_or_empty(sp_get_port_name(p));
  info.description = c_str_or_empty(sp_get_port_description(p));
  switch (sp_get_port_transport(p)) {
    case SP_TRANSPORT_USB: {
      info.transport = "usb";
      int vid = -1, pid = -1;
      if (sp_get_port_usb_vid_pid(p, &vid, &pid) == SP_OK) {
        info.usb_vid = vid;
        info.usb_pid = pid;
      }
      info.usb_serial = c_str_or_empty(sp_get_port_usb_serial(p));
      break;
    }
    case SP_TRANSPORT_BLUETOOTH: info.transport = "bluetooth"; break;
    default: info.transport = "native"; break;
  }
  return info;
}

class LibSerialPort final : public SerialPort {
 public:
  LibSerialPort(sp_port* p, std::string name) : port_(p), name_(std::move(name)) {}
  ~LibSerialPort() override {
    sp_close(port_);
    sp_free_port(port_);
  }
  long write(const uint8_t* data, std::size_t n, int timeout_ms) override {
    if (n == 0) return 0;
    return write_checked(data, n, timeout_ms);
  }
  // Not sp_blocking_read: at a hang-up the tty polls readable and reads 0 bytes, and
  // libserialport 0.1.1 loops on that until the timeout at full CPU (28 s in a mid-erase unplug).
  // Here poll() tells a hang-up (POLLHUP/POLLERR, or readable with nothing to read) from data.
  long read(uint8_t* data, std::size_t n, int timeout_ms) override {
    if (n == 0) return 0;
    const int h = fd();
    if (h < 0) {
      error_ = "the port is not open";
      return -1;
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms < 0 ? 0 : timeout_ms);
    std::size_t got = 0;
    for (;;) {
      const sp_return r = sp_nonblocking_read(port_, data + got, n - got);
      if (r < 0) {
        error_ = "read failed: " + last_sp_error();
        return got ? static_cast<long>(got) : -1;
      }
      got += static_cast<std::size_t>(r);
      if (got == n) return static_cast<long>(got);
      const auto left = std::max<long long>(
          0, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
      pollfd pf{h, POLLIN, 0};  // with left 0 too: a hang-up shows even to a non-blocking read
      const int pr = ::poll(&pf, 1, static_cast<int>(left));
      if (pr < 0) {
        if (errno == EINTR) continue;
        error_ = std::string("poll failed: ") + std::strerror(errno);
        return got ? static_cast<long>(got) : -1;
      }
      if (pr == 0) {
        if (left == 0) return static_cast<long>(got);
        continue;
      }
      if (pf.revents & (POLLHUP | POLLERR | POLLNVAL)) {
        // Bytes that arrived before the hang-up are still delivered; the next call reports it.
        const sp_return last = sp_nonblocking_read(port_, data + got, n - got);
        if (last > 0) return static_cast<long>(got + static_cast<std::size_t>(last));
        error_ = "the port hung up (the adapter was unplugged, reset or lost power)";
        return got ? static_cast<long>(got) : -1;
      }
    }
  }
  long write_checked(const uint8_t* data, std::size_t n, int timeout_ms) {
    // sp_blocking_write's timeout 0 means no timeout at all: a stalled peer would hang us.
    const sp_return r = timeout_ms <= 0 ? sp_nonblocking_write(port_, data, n) : sp_blocking_write(port_, data, n, static_cast<unsigned>(timeout_ms));
    if (r < 0) error_ = "write failed: " + last_sp_error();
    return r < 0 ? -1 : static_cast<long>(r);
  }
  std::string last_error() const override { return error_; }
  void flush_input() override { sp_flush(port_, SP_BUF_INPUT); }
  bool set_dtr(bool on) override { return sp_set_dtr(port_, on ? SP_DTR_ON : SP_DTR_OFF) == SP_OK; }
  bool set_rts(bool on) override { return sp_set_rts(port_, on ? SP_RTS_ON : SP_RTS_OFF) == SP_OK; }
  int fd() const override {
    int fd = -1;
    return sp_get_port_handle(port_, &fd) == SP_OK ? fd : -1;
  }
  const std::string& name() const override { return name_; }

 private:
  sp_port* port_;
  std::string name_;
  std::string error_;
};

}  // namespace

std::vector<SerialPortInfo> list_serial_ports() {
  std::vector<SerialPortInfo> out;
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) return out;
  for (int i = 0; ports[i]; ++i) out.push_back(info_of(ports[i]));
  sp_free_port_list(ports);
  return out;
}

SerialPortInfo serial_port_info(const std::string& name) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(name.c_str(), &p) != SP_OK)
    throw InputError(name, "no such serial port (" + last_sp_error() + "); `softgrasp-flash --list` shows the ports");
  SerialPortInfo info = info_of(p);
  sp_free_port(p);
  return info;
}

std::unique_ptr<SerialPort> open_serial_port(const std::string& name, const SerialSettings& s) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(name.c_str(), &p) != SP_OK)
    throw InputError(name, "no such serial port (" + last_sp_error() + "); `softgrasp-flash --list` shows the ports");
  if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string why = last_sp_error();
    sp_free_port(p);
    throw InputError(name, "cannot open the serial port: " + why +
                               " (is it busy in another program, or do you need to be in the dialout group?)");
  }
  auto fail = [&](const std::string& what) {
    const std::string why = last_sp_error();
    sp_close(p);
    sp_free_port(p);
    throw InputError(name, "cannot set " + what + ": " + why);
  };
  if (s.data_bits < 5 || s.data_bits > 8) {
    sp_close(p);
    sp_free_port(p);
    throw InputError(name, "data bits must be 5..8, got " + std::to_string(s.data_bits));
  }
  if (s.stop_bits != 1 && s.stop_bits != 2) {
    sp_close(p);
    sp_free_port(p);
    throw InputError(name, "stop bits must be 1 or 2, got " + std::to_string(s.stop_bits));
  }
  if (sp_set_baudrate(p, s.baud) != SP_OK) fail("baud rate " + std::to_string(s.baud));
  if (sp_set_bits(p, s.data_bits) != SP_OK) fail("data bits");
  const sp_parity par = s.parity == Parity::kEven ? SP_PARITY_EVEN : s.parity == Parity::kOdd ? SP_PARITY_ODD : SP_PARITY_NONE;
  if (sp_set_parity(p, par) != SP_OK) fail("parity");
  if (sp_set_stopbits(p, s.stop_bits) != SP_OK) fail("stop bits");
  // No flow control, and the modem lines left as the kernel set them on open: DTR/RTS may be
  // wired to NRST/BOOT0 (softgrasp-flash --boot-seq), so only an explicit set_dtr/set_rts moves them.
  if (sp_set_xon_xoff(p, SP_XONXOFF_DISABLED) != SP_OK || sp_set_cts(p, SP_CTS_IGNORE) != SP_OK ||
      sp_set_dsr(p, SP_DSR_IGNORE) != SP_OK)
    fail("flow control off");
  return std::make_unique<LibSerialPort>(p, name);
}

}  // namespace softgrasp
