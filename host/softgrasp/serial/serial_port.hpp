// A serial port on the host, through libserialport (sigrok) — the one way softgrasp's host tools
// open a UART: the STM32 ROM bootloader (softgrasp-flash, 8E1), SLCAN USB-CAN adapters
// (8N1) and, in the hardware-in-the-loop plant, the servo buses. One small interface so the
// protocol code above it is tested against the real library over a pseudo-terminal
// (tests/support/serial_pty, see its README.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace softgrasp {

enum class Parity { kNone, kEven, kOdd };

struct SerialSettings {
  int baud = 115200;             // bit/s
  int data_bits = 8;
  Parity parity = Parity::kNone;
  int stop_bits = 1;
};

// One port found by list_serial_ports(): what `softgrasp-flash --list` shows.
struct SerialPortInfo {
  std::string name;         // device path, e.g. /dev/ttyUSB0
  std::string description;  // libserialport's description
  std::string transport;    // "usb", "bluetooth", "native"
  int usb_vid = -1;         // USB vendor id, -1 when not a USB port
  int usb_pid = -1;         // USB product id, -1 when not a USB port
  std::string usb_serial;   // USB serial number, may be empty
};

std::vector<SerialPortInfo> list_serial_ports();

// What libserialport knows about one port by name (transport, USB ids); throws InputError naming
// the port when it does not exist.
SerialPortInfo serial_port_info(const std::string& name);

// An open port. Hot-path calls return counts/status and never throw; open_serial_port throws
// InputError naming the port and the reason (missing device, permission, busy).
class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // Writes all bytes, blocking up to timeout_ms; returns the number written (< n on timeout),
  // or -1 on an I/O error. timeout_ms <= 0 writes what the output buffer takes now and never
  // waits (libserialport's blocking write takes 0 as "forever": issue 19 item 7).
  virtual long write(const uint8_t* data, std::size_t n, int timeout_ms) = 0;
  // Reads up to n bytes, returning as soon as n arrived or timeout_ms passed; returns the number
  // read (0 on timeout), or -1 on an I/O error - a hang-up included (a USB adapter unplugged:
  // the tty then reads end-of-file at once, which is never taken for a timeout).
  virtual long read(uint8_t* data, std::size_t n, int timeout_ms) = 0;
  // Discards what is waiting in the input buffer.
  virtual void flush_input() = 0;
  // Modem lines (BOOT0/reset sequencing of a USB-UART adapter); false when the port cannot.
  virtual bool set_dtr(bool on) = 0;
  virtual bool set_rts(bool on) = 0;
  virtual const std::string& name() const = 0;
  // The OS descriptor, for poll() in event loops (SLCAN's poll_fd); -1 when there is none.
  virtual int fd() const { return -1; }
  // Why the last read/write returned -1, in words ("the port hung up: ..."); "" when unknown.
  virtual std::string last_error() const { return {}; }
};

std::unique_ptr<SerialPort> open_serial_port(const std::string& name, const SerialSettings& s);

}  // namespace softgrasp
