#include "softgrasp/flash/sim_bootloader.hpp"

#include "softgrasp/flash/stm32_bootloader.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace softgrasp::flash {
namespace {
constexpr uint32_t kSramBase = 0x20000000u;
constexpr uint32_t kSramBytes = 128u * 1024u;  // STM32F405 SRAM1 + SRAM2 (RM0090 2.3.1)

// Datasheet typical sector erase times (DS8626 table 40, x32): 16 KiB 250 ms, 64 KiB 550 ms,
// 128 KiB 1 s; small F1 pages 20 ms.
double typical_erase_ms(uint32_t size_bytes) {
  if (size_bytes >= 128u * 1024u) return 1000;
  if (size_bytes >= 64u * 1024u) return 550;
  if (size_bytes >= 16u * 1024u) return 250;
  return 20;
}
}  // namespace

const std::vector<uint8_t>& SimBootloader::command_list() {
  // AN3155 / AN2606: the STM32F40x/41x USART bootloader v3.1.
  static const std::vector<uint8_t> cmds = {0x00, 0x01, 0x02, 0x11, 0x21, 0x31, 0x44, 0x63, 0x73, 0x82, 0x92};
  return cmds;
}

SimBootloader::SimBootloader(SimConfig cfg, std::function<void(double)> sleep_ms)
    : cfg_(cfg), sleep_ms_(std::move(sleep_ms)) {
  const ChipInfo* c = find_chip(cfg.pid);
  if (!c) throw std::invalid_argument("simulated bootloader: product id not in the chip table");
  chip_ = *c;
  flash_.assign(chip_.flash_size_bytes, cfg.initial_fill);
  sram_.assign(kSramBytes, 0);
}

void SimBootloader::nack() {
  out_.push_back(0x1F);
  ++counters_.nacks;
  state_ = State::kCommand;
}

void SimBootloader::reset() {
  ++counters_.resets;  // (bytes already answered stay on the wire)
  buf_.clear();
  state_ = State::kAutobaud;
}

void SimBootloader::reboot() {
  deaf_bytes_ = 0;
  out_.clear();
  buf_.clear();
  state_ = State::kAutobaud;
}

uint8_t* SimBootloader::memory_at(uint32_t a, std::size_t n) {
  const uint64_t end = uint64_t(a) + n;
  if (a >= chip_.flash_base && end <= chip_.flash_end()) return flash_.data() + (a - chip_.flash_base);
  if (a >= kSramBase && end <= uint64_t(kSramBase) + kSramBytes) return sram_.data() + (a - kSramBase);
  return nullptr;
}

void SimBootloader::start_command(uint8_t code) {
  ++counters_.commands;
  if (counters_.commands == cfg_.faults.nack_command) return nack();
  code_ = code;
  buf_.clear();
  switch (code) {
    case kCmdGet: {
      ack();
      const auto& cmds = command_list();
      out_.push_back(static_cast<uint8_t>(cmds.size()));  // N = number of bytes that follow - 1
      out_.push_back(cfg_.version);
      for (uint8_t c : cmds) out_.push_back(c);
      ack();
      state_ = State::kCommand;
      return;
    }
    case kCmdGetVersion:
      ack();
      out_.push_back(cfg_.version);
      out_.push_back(0x00);  // option bytes 1 and 2 (AN3155 3.2)
      out_.push_back(0x00);
      ack();
      state_ = State::kCommand;
      return;
    case kCmdGetId:
      ack();
      out_.push_back(0x01);
      out_.push_back(static_cast<uint8_t>(cfg_.pid >> 8));
      out_.push_back(static_cast<uint8_t>(cfg_.pid));
      ack();
      state_ = State::kCommand;
      return;
    case kCmdRead:
    case kCmdGo:
      ack();
      state_ = State::kAddress;
      return;
    case kCmdWrite:
      ack();
      ++counters_.writes;
      current_write_ = counters_.writes;
      write_dropped_ = false;
      state_ = State::kAddress;
      return;
    case kCmdExtendedErase:
      ack();
      state_ = State::kEraseHeader;
      return;
    default:
      return nack();  // 0x43 (not on F4), protection commands (not modelled), unknown codes
  }
}

void SimBootloader::on_address() {
  const uint8_t x = buf_[0] ^ buf_[1] ^ buf_[2] ^ buf_[3];
  if (x != buf_[4]) return nack();
  address_ = uint32_t(buf_[0]) << 24 | uint32_t(buf_[1]) << 16 | uint32_t(buf_[2]) << 8 | buf_[3];
  buf_.clear();
  if (!memory_at(address_, 1)) return nack();
  if (code_ == kCmdRead) {
    ack();
    state_ = State::kReadLength;
  } else if (code_ == kCmdWrite) {
    if (address_ % 4 != 0) return nack();
    ack();
    state_ = State::kWriteData;
    expect_ = 0;  // known once N arrives
  } else {  // Go: the vector table at address must lie in flash or SRAM
    if (!memory_at(address_, 8)) return nack();
    ack();
    go_address_ = address_;
    go_address_set_ = true;
    state_ = State::kRunning;
  }
}

void SimBootloader::on_write_complete() {
  const std::size_t n = std::size_t(buf_[0]) + 1;
  uint8_t x = 0;
  for (std::size_t i = 0; i < n + 1; ++i) x ^= buf_[i];
  if (x != buf_[n + 1]) return nack();
  if (current_write_ == cfg_.faults.nack_write) return nack();
  uint8_t* mem = memory_at(address_, n);
  if (!mem || n % 4 != 0) return nack();
  const bool in_flash = address_ >= chip_.flash_base && address_ < chip_.flash_end();
  if (in_flash)
    for (std::size_t i = 0; i < n; ++i)
      if (mem[i] != 0xFF && buf_[1 + i] != 0xFF) return nack();  // not erased: refuse the block
  for (std::size_t i = 0; i < n; ++i)
    if (!in_flash || buf_[1 + i] != 0xFF) mem[i] = buf_[1 + i];
  ack();
  state_ = State::kCommand;
}

void SimBootloader::erase_sector(std::size_t i) {
  const FlashSector& s = chip_.sectors[i];
  std::fill_n(flash_.begin() + (s.address - chip_.flash_base), s.size_bytes, uint8_t(0xFF));
  const double ms = typical_erase_ms(s.size_bytes) * cfg_.erase_time_scale;
  counters_.erase_time_ms += ms;
  counters_.erased_sectors.push_back(s.number);
  if (sleep_ms_ && ms > 0) sleep_ms_(ms);
}

void SimBootloader::on_erase_complete() {
  const uint16_t hdr = static_cast<uint16_t>(buf_[0] << 8 | buf_[1]);
  uint8_t x = 0;
  for (std::size_t i = 0; i + 1 < buf_.size(); ++i) x ^= buf_[i];
  ++erase_requests_;  // every well-framed erase request counts for the faults, NACKed or not
  if (erase_requests_ == cfg_.faults.hangup_in_erase) {
    state_ = State::kHungUp;  // deaf from now on
    return;
  }
  if (erase_requests_ == cfg_.faults.nack_erase) return nack();
  if (hdr == 0xFFFF) {  // mass erase: FF FF then checksum 00
    if (buf_[2] != 0x00) return nack();
    ++counters_.erases;
    for (std::size_t i = 0; i < chip_.sectors.size(); ++i) erase_sector(i);
    ack();
    state_ = State::kCommand;
    return;
  }
  if (x != buf_.back()) return nack();
  std::vector<std::size_t> todo;
  for (std::size_t k = 2; k + 1 < buf_.size(); k += 2) {
    const uint16_t num = static_cast<uint16_t>(buf_[k] << 8 | buf_[k + 1]);
    if (num >= chip_.sectors.size()) return nack();
    todo.push_back(num);
  }
  ++counters_.erases;
  for (std::size_t i : todo) erase_sector(i);
  ack();
  state_ = State::kCommand;
}

void SimBootloader::receive(uint8_t b) {
  switch (state_) {
    case State::kRunning:
    case State::kHungUp:
      return;
    case State::kAutobaud:
      if (deaf_bytes_ > 0) {
        --deaf_bytes_;
        return;
      }
      if (b == kAutobaud) {
        ++counters_.autobauds;
        ack();
        state_ = State::kCommand;
      }
      return;
    case State::kCommand:
      code_ = b;
      state_ = State::kComplement;
      return;
    case State::kComplement:
      if (static_cast<uint8_t>(code_ ^ 0xFF) != b) return nack();
      return start_command(code_);
    case State::kAddress:
      buf_.push_back(b);
      if (buf_.size() == 5) on_address();
      return;
    case State::kReadLength:
      buf_.push_back(b);
      if (buf_.size() == 2) {
        const std::size_t n = std::size_t(buf_[0]) + 1;
        const uint8_t* mem = memory_at(address_, n);
        if (static_cast<uint8_t>(buf_[0] ^ 0xFF) != buf_[1] || !mem) return nack();
        ack();
        ++counters_.reads;
        for (std::size_t i = 0; i < n; ++i) out_.push_back(mem[i]);
        if (counters_.reads == cfg_.faults.corrupt_in_read) out_[out_.size() - n + n / 2] ^= 0x10;  // in transit
        buf_.clear();
        state_ = State::kCommand;
      }
      return;
    case State::kWriteData:
      if (buf_.empty()) expect_ = std::size_t(b) + 3;  // N - 1, then N data bytes, then the checksum
      if (current_write_ == cfg_.faults.drop_in_write && !write_dropped_ && buf_.size() == 10) {
        write_dropped_ = true;  // this byte never reaches the device, which now waits for one more
        return;
      }
      if (current_write_ == cfg_.faults.reset_in_write && buf_.size() == expect_ / 2) {
        // Rebooting while the rest of the frame is on the line: those bytes are lost, so a data
        // byte 0x7F among them cannot pass for an autobaud.
        deaf_bytes_ = expect_ - buf_.size() - 1;
        return reset();
      }
      buf_.push_back(b);
      if (buf_.size() == expect_) on_write_complete();
      return;
    case State::kEraseHeader:
      buf_.push_back(b);
      if (buf_.size() == 2) {
        const uint16_t hdr = static_cast<uint16_t>(buf_[0] << 8 | buf_[1]);
        if (hdr == 0xFFFE || hdr == 0xFFFD) {  // bank erases: the F405 has one bank
          expect_ = 3;
        } else {
          expect_ = hdr == 0xFFFF ? 3 : 2 + 2 * (std::size_t(hdr) + 1) + 1;
        }
        state_ = State::kEraseBody;
      }
      return;
    case State::kEraseBody:
      buf_.push_back(b);
      if (buf_.size() == expect_) {
        const uint16_t hdr = static_cast<uint16_t>(buf_[0] << 8 | buf_[1]);
        if (hdr == 0xFFFE || hdr == 0xFFFD) return nack();
        on_erase_complete();
      }
      return;
  }
}

std::size_t SimBootloader::take_output(uint8_t* out, std::size_t n) {
  std::size_t k = 0;
  while (k < n && !out_.empty()) {
    out[k++] = out_.front();
    out_.pop_front();
  }
  return k;
}

long SimSerialPort::write(const uint8_t* data, std::size_t n, int) {
  for (std::size_t i = 0; i < n; ++i) dev_.receive(data[i]);
  return static_cast<long>(n);
}

long SimSerialPort::read(uint8_t* data, std::size_t n, int timeout_ms) {
  const std::size_t k = dev_.take_output(data, n);
  if (k == 0 && timeout_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
  return static_cast<long>(k);
}

void SimSerialPort::flush_input() {
  uint8_t sink[256];
  while (dev_.take_output(sink, sizeof sink) > 0) {
  }
}

}  // namespace softgrasp::flash
