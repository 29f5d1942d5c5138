// Host side of the STM32 ROM bootloader's UART protocol (ST AN3155), over a SerialPort opened
// 8E1. One call per command; each returns a status (no exceptions on this path) and every wait
// is bounded by a named timeout of BootloaderTimeouts. Byte layouts (AN3155 section 3):
//   command   : CODE, CODE ^ 0xFF                           -> ACK 0x79 | NACK 0x1F
//   address   : A31..24, A23..16, A15..8, A7..0, XOR of them -> ACK | NACK
//   Get  0x00 : ACK, N = count - 1, version, N command codes, ACK
//   GetID 0x02: ACK, N = 1, PID MSB, PID LSB, ACK
//   Read 0x11 : address; N - 1, (N - 1) ^ 0xFF -> ACK, then N bytes (N <= 256)
//   Write 0x31: address (4-aligned); N - 1, N data bytes (N multiple of 4, <= 256),
//               XOR of (N - 1) and the data                  -> ACK once programmed
//   Ext. erase 0x44: 0xFFFF 0x00 = mass erase; else (N - 1) as u16, N u16 page/sector numbers
//               (MSB first), XOR of all those bytes           -> ACK once erased (can take s)
//   Go 0x21   : address -> ACK, then the device jumps (SP from address, PC from address + 4)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "softgrasp/serial/serial_port.hpp"

namespace softgrasp::flash {

constexpr uint8_t kAck = 0x79, kNack = 0x1F, kAutobaud = 0x7F;
constexpr uint8_t kCmdGet = 0x00, kCmdGetVersion = 0x01, kCmdGetId = 0x02, kCmdRead = 0x11, kCmdGo = 0x21,
                  kCmdWrite = 0x31, kCmdErase = 0x43, kCmdExtendedErase = 0x44;
constexpr std::size_t kMaxBlockBytes = 256;

enum class BlStatus {
  kOk,
  kTimeout,   // no (complete) answer within the timeout
  kNack,      // the device answered NACK
  kBadReply,  // an answer that is neither ACK nor NACK, or a malformed reply
  kIoError,   // the serial port failed
  kBadArgument,
};
const char* to_string(BlStatus s);

struct BootloaderTimeouts {
  int autobaud_ms = 500;   // 0x7F -> ACK (the bootloader answers within a byte time)
  int ack_ms = 1000;       // command / address / length bytes -> ACK
  int read_ms = 1000;      // the N bytes of a Read Memory after its ACK
  int write_ms = 1000;     // a Write Memory block -> ACK (programming 256 bytes takes ~ms)
  int go_ms = 1000;        // Go -> ACK
  int resync_probe_ms = 100;  // per probe byte while resynchronising after a lost byte
};

struct BootloaderInfo {
  uint8_t version = 0;            // BCD-ish, 0x31 = v3.1
  std::vector<uint8_t> commands;  // as listed by Get
  bool supports(uint8_t cmd) const;
};

class Stm32Bootloader {
 public:
  explicit Stm32Bootloader(SerialPort& port, BootloaderTimeouts t = {});

  // Autobaud: 0x7F -> ACK. A device that is already synchronised takes 0x7F as a command byte
  // and NACKs the next one: that also counts as synchronised (as in stm32flash).
  BlStatus sync();
  BlStatus get(BootloaderInfo& info);
  BlStatus get_id(uint16_t& pid);
  BlStatus read_memory(uint32_t address, uint8_t* out, std::size_t n);  // 1 <= n <= 256
  // address 4-aligned, 1 <= n <= 256; the block is padded with 0xFF to a multiple of 4 bytes.
  BlStatus write_memory(uint32_t address, const uint8_t* data, std::size_t n);
  // Extended Erase (0x44) of the listed pages/sectors, or the legacy Erase (0x43, u8 numbers)
  // when use_legacy; timeout_ms bounds the wait for the final ACK.
  BlStatus erase_pages(const std::vector<uint16_t>& pages, int timeout_ms, bool use_legacy = false);
  BlStatus mass_erase(int timeout_ms, bool use_legacy = false);
  BlStatus go(uint32_t address);

  // After a timeout in the middle of a command: pushes filler bytes until the device NACKs (it
  // is then waiting for a command). kOk when it did; kTimeout when it does not answer at all (a
  // device that reset waits for autobaud and ignores everything else).
  BlStatus resync();

  const BootloaderTimeouts& timeouts() const { return t_; }
  // Detail of the last kBadReply (what arrived where an ACK was expected), for messages.
  const std::string& last_detail() const { return detail_; }
  // The port's reason for the last kIoError ("the port hung up ..."), "" when it gives none.
  std::string port_error() const { return port_.last_error(); }

 private:
  BlStatus send(const uint8_t* data, std::size_t n);
  BlStatus wait_ack(int timeout_ms);
  BlStatus command(uint8_t code);
  BlStatus send_address(uint32_t address, int timeout_ms);
  BlStatus read_exact(uint8_t* out, std::size_t n, int timeout_ms);

  SerialPort& port_;
  BootloaderTimeouts t_;
  std::string detail_;
};

}  // namespace softgrasp::flash
