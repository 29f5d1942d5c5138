#include "softgrasp/flash/stm32_bootloader.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace softgrasp::flash {
namespace {
using Clock = std::chrono::steady_clock;
int ms_left(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left < 0 ? 0 : static_cast<int>(left);
}
}  // namespace

const char* to_string(BlStatus s) {
  switch (s) {
    case BlStatus::kOk: return "ok";
    case BlStatus::kTimeout: return "no answer (timeout)";
    case BlStatus::kNack: return "NACK";
    case BlStatus::kBadReply: return "unexpected reply";
    case BlStatus::kIoError: return "serial I/O error";
    case BlStatus::kBadArgument: return "bad argument";
  }
  return "?";
}

bool BootloaderInfo::supports(uint8_t cmd) const {
  return std::find(commands.begin(), commands.end(), cmd) != commands.end();
}

Stm32Bootloader::Stm32Bootloader(SerialPort& port, BootloaderTimeouts t) : port_(port), t_(t) {}

BlStatus Stm32Bootloader::send(const uint8_t* data, std::size_t n) {
  const long w = port_.write(data, n, t_.ack_ms);
  if (w < 0) return BlStatus::kIoError;
  return static_cast<std::size_t>(w) == n ? BlStatus::kOk : BlStatus::kTimeout;
}

BlStatus Stm32Bootloader::read_exact(uint8_t* out, std::size_t n, int timeout_ms) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::size_t got = 0;
  while (got < n) {
    const long r = port_.read(out + got, n - got, std::max(1, ms_left(deadline)));
    if (r < 0) return BlStatus::kIoError;
    got += static_cast<std::size_t>(r);
    if (got < n && ms_left(deadline) == 0) return BlStatus::kTimeout;
  }
  return BlStatus::kOk;
}

BlStatus Stm32Bootloader::wait_ack(int timeout_ms) {
  uint8_t b = 0;
  const BlStatus s = read_exact(&b, 1, timeout_ms);
  if (s != BlStatus::kOk) return s;
  if (b == kAck) return BlStatus::kOk;
  if (b == kNack) return BlStatus::kNack;
  char msg[64];
  std::snprintf(msg, sizeof msg, "0x%02X where ACK/NACK was expected", b);
  detail_ = msg;
  return BlStatus::kBadReply;
}

BlStatus Stm32Bootloader::command(uint8_t code) {
  port_.flush_input();  // a late answer to an earlier, timed-out command must not pass for this one's
  const uint8_t c[2] = {code, static_cast<uint8_t>(code ^ 0xFF)};
  BlStatus s = send(c, 2);
  if (s != BlStatus::kOk) return s;
  return wait_ack(t_.ack_ms);
}

BlStatus Stm32Bootloader::send_address(uint32_t a, int timeout_ms) {
  uint8_t b[5] = {uint8_t(a >> 24), uint8_t(a >> 16), uint8_t(a >> 8), uint8_t(a), 0};
  b[4] = b[0] ^ b[1] ^ b[2] ^ b[3];
  BlStatus s = send(b, 5);
  if (s != BlStatus::kOk) return s;
  return wait_ack(timeout_ms);
}

BlStatus Stm32Bootloader::sync() {
  port_.flush_input();
  const uint8_t init = kAutobaud;
  BlStatus s = send(&init, 1);
  if (s != BlStatus::kOk) return s;
  s = wait_ack(t_.autobaud_ms);
  if (s == BlStatus::kOk || s == BlStatus::kNack) return BlStatus::kOk;  // NACK: already synchronised
  if (s != BlStatus::kTimeout) return s;
  // Already synchronised and holding our 0x7F as the first byte of a command: a second byte
  // completes a command whose complement is wrong, which the bootloader NACKs.
  s = send(&init, 1);
  if (s != BlStatus::kOk) return s;
  s = wait_ack(t_.autobaud_ms);
  return s == BlStatus::kNack || s == BlStatus::kOk ? BlStatus::kOk : s;
}

BlStatus Stm32Bootloader::get(BootloaderInfo& info) {
  BlStatus s = command(kCmdGet);
  if (s != BlStatus::kOk) return s;
  uint8_t n = 0;
  if ((s = read_exact(&n, 1, t_.read_ms)) != BlStatus::kOk) return s;
  std::vector<uint8_t> body(std::size_t(n) + 1);
  if ((s = read_exact(body.data(), body.size(), t_.read_ms)) != BlStatus::kOk) return s;
  info.version = body[0];
  info.commands.assign(body.begin() + 1, body.end());
  return wait_ack(t_.ack_ms);
}

BlStatus Stm32Bootloader::get_id(uint16_t& pid) {
  BlStatus s = command(kCmdGetId);
  if (s != BlStatus::kOk) return s;
  uint8_t n = 0;
  if ((s = read_exact(&n, 1, t_.read_ms)) != BlStatus::kOk) return s;
  std::vector<uint8_t> body(std::size_t(n) + 1);
  if ((s = read_exact(body.data(), body.size(), t_.read_ms)) != BlStatus::kOk) return s;
  if ((s = wait_ack(t_.ack_ms)) != BlStatus::kOk) return s;
  if (n != 1) {
    detail_ = "Get ID returned " + std::to_string(n + 1) + " bytes, expected 2";
    return BlStatus::kBadReply;
  }
  pid = static_cast<uint16_t>(body[0] << 8 | body[1]);
  return BlStatus::kOk;
}

BlStatus Stm32Bootloader::read_memory(uint32_t address, uint8_t* out, std::size_t n) {
  if (n == 0 || n > kMaxBlockBytes) return BlStatus::kBadArgument;
  BlStatus s = command(kCmdRead);
  if (s != BlStatus::kOk) return s;
  if ((s = send_address(address, t_.ack_ms)) != BlStatus::kOk) return s;
  const uint8_t len[2] = {uint8_t(n - 1), uint8_t((n - 1) ^ 0xFF)};
  if ((s = send(len, 2)) != BlStatus::kOk) return s;
  if ((s = wait_ack(t_.ack_ms)) != BlStatus::kOk) return s;
  return read_exact(out, n, t_.read_ms);
}

BlStatus Stm32Bootloader::write_memory(uint32_t address, const uint8_t* data, std::size_t n) {
  if (n == 0 || n > kMaxBlockBytes || address % 4 != 0) return BlStatus::kBadArgument;
  BlStatus s = command(kCmdWrite);
  if (s != BlStatus::kOk) return s;
  if ((s = send_address(address, t_.ack_ms)) != BlStatus::kOk) return s;
  const std::size_t padded = (n + 3) / 4 * 4;
  uint8_t frame[kMaxBlockBytes + 2];
  frame[0] = static_cast<uint8_t>(padded - 1);
  uint8_t x = frame[0];
  for (std::size_t i = 0; i < padded; ++i) {
    frame[1 + i] = i < n ? data[i] : 0xFF;
    x ^= frame[1 + i];
  }
  frame[1 + padded] = x;
  if ((s = send(frame, padded + 2)) != BlStatus::kOk) return s;
  return wait_ack(t_.write_ms);
}

BlStatus Stm32Bootloader::erase_pages(const std::vector<uint16_t>& pages, int timeout_ms, bool use_legacy) {
  if (pages.empty()) return BlStatus::kBadArgument;
  std::vector<uint8_t> b;
  if (use_legacy) {
    if (pages.size() > 255) return BlStatus::kBadArgument;
    b.push_back(static_cast<uint8_t>(pages.size() - 1));
    for (uint16_t p : pages) {
      if (p > 0xFF) return BlStatus::kBadArgument;
      b.push_back(static_cast<uint8_t>(p));
    }
  } else {
    if (pages.size() > 0xFFF0) return BlStatus::kBadArgument;
    const uint16_t n1 = static_cast<uint16_t>(pages.size() - 1);
    b.push_back(uint8_t(n1 >> 8));
    b.push_back(uint8_t(n1));
    for (uint16_t p : pages) {
      b.push_back(uint8_t(p >> 8));
      b.push_back(uint8_t(p));
    }
  }
  uint8_t x = 0;
  for (uint8_t v : b) x ^= v;
  b.push_back(x);
  BlStatus s = command(use_legacy ? kCmdErase : kCmdExtendedErase);
  if (s != BlStatus::kOk) return s;
  if ((s = send(b.data(), b.size())) != BlStatus::kOk) return s;
  return wait_ack(timeout_ms);
}

BlStatus Stm32Bootloader::mass_erase(int timeout_ms, bool use_legacy) {
  BlStatus s = command(use_legacy ? kCmdErase : kCmdExtendedErase);
  if (s != BlStatus::kOk) return s;
  const uint8_t ext[3] = {0xFF, 0xFF, 0x00}, legacy[2] = {0xFF, 0x00};
  if ((s = use_legacy ? send(legacy, 2) : send(ext, 3)) != BlStatus::kOk) return s;
  return wait_ack(timeout_ms);
}

BlStatus Stm32Bootloader::go(uint32_t address) {
  BlStatus s = command(kCmdGo);
  if (s != BlStatus::kOk) return s;
  // The ACK comes before the jump; a NACK means no valid vector table at address.
  return send_address(address, t_.go_ms);
}

BlStatus Stm32Bootloader::resync() {
  // Whatever command the device is in the middle of (at most 256 data bytes + checksum
  // outstanding), 0xFF fillers complete it with a wrong checksum or complement, and 0xFF 0xFF in
  // the command state is a command with a wrong complement: each ends in a NACK and never in an
  // action (0xFF 0xFF 0xFF is not the 0xFF 0xFF 0x00 of a mass erase).
  std::vector<uint8_t> filler(kMaxBlockBytes + 8, 0xFF);
  if (send(filler.data(), filler.size()) != BlStatus::kOk) return BlStatus::kIoError;
  uint8_t sink[512];
  for (;;) {  // drain every ACK/NACK the fillers caused
    const long r = port_.read(sink, sizeof sink, t_.resync_probe_ms);
    if (r < 0) return BlStatus::kIoError;
    if (r == 0) break;
  }
  // Now in the command state, possibly holding one filler as a first command byte: one or two
  // more probes end in a NACK.
  const uint8_t probe = 0xFF;
  for (int i = 0; i < 2; ++i) {
    if (send(&probe, 1) != BlStatus::kOk) return BlStatus::kIoError;
    const BlStatus s = wait_ack(t_.resync_probe_ms);
    if (s == BlStatus::kNack) return BlStatus::kOk;
    if (s == BlStatus::kIoError) return s;
  }
  return BlStatus::kTimeout;
}

}  // namespace softgrasp::flash
