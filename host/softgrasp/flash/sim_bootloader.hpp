// A simulated STM32 ROM bootloader (AN3155 over UART), byte for byte: the device side of
// stm32_bootloader.hpp, for tests and for `softgrasp-sim-bootloader` on a pseudo-terminal.
//  - waits for 0x7F (autobaud), answers ACK; before that every other byte is ignored;
//  - Get (v3.1 and the STM32F4 command list), Get Version, Get ID, Read Memory, Write Memory,
//    Extended Erase (sector numbers, or 0xFFFF mass erase) and Go, with the NACKs of the real
//    device for a bad complement/checksum, an address outside flash/SRAM, an unaligned write;
//    the protection commands (0x63 0x73 0x82 0x92) are listed by Get but NACKed (not modelled);
//  - a flash model: erased state 0xFF, a byte can be programmed only while erased (writing a
//    programmed byte NACKs the block, as forgetting the erase would on the real part), sectors
//    of the chip table (chips.hpp) erased in a time proportional to the datasheet's typical
//    times (scaled by erase_time_scale; tests use a tiny scale);
//  - faults on request (SimFaults), each counted from 1 over the device's whole life, so a
//    retry or a second run is not hit again.
// Go sets the device running (every byte ignored) until reboot(), as a board reset with BOOT0
// held high would bring it back into the bootloader.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "softgrasp/flash/chips.hpp"
#include "softgrasp/serial/serial_port.hpp"

namespace softgrasp::flash {

struct SimFaults {
  int nack_command = 0;    // NACK the n-th command (its two code bytes) of any kind; 0 = never
  int nack_write = 0;      // NACK the n-th Write Memory after its data (nothing programmed)
  int drop_in_write = 0;   // lose one data byte of the n-th Write Memory (the host must resync)
  int reset_in_write = 0;  // reset half way through the n-th Write Memory's data: autobaud lost
  int nack_erase = 0;      // NACK the n-th erase once its list arrived (nothing erased)
  int corrupt_in_read = 0; // flip one bit of one data byte of the n-th Read Memory reply (the line, not the flash)
  int hangup_in_erase = 0; // the adapter vanishes once the n-th erase's list arrived (hung_up(); the pty server closes)
};

struct SimConfig {
  uint16_t pid = kPidStm32F405;
  uint8_t version = 0x31;
  double erase_time_scale = 1.0;  // 1 = datasheet typical: 16 KiB 250 ms, 64 KiB 550 ms, 128 KiB 1 s
  uint8_t initial_fill = 0xFF;    // flash content at power-up (0xFF = erased)
  SimFaults faults;
};

struct SimCounters {
  int commands = 0, writes = 0, reads = 0, erases = 0, nacks = 0, resets = 0, autobauds = 0;
  std::vector<uint16_t> erased_sectors;  // in order, every sector erased (mass erase: all)
  double erase_time_ms = 0;              // simulated time spent erasing
};

class SimBootloader {
 public:
  // sleep_ms: how erase time passes (the pty server really sleeps; in-process tests may not).
  explicit SimBootloader(SimConfig cfg, std::function<void(double)> sleep_ms = {});

  void receive(uint8_t byte);  // one byte from the host
  // Moves up to n pending output bytes to out; returns the count.
  std::size_t take_output(uint8_t* out, std::size_t n);
  std::size_t pending_output() const { return out_.size(); }

  bool running() const { return state_ == State::kRunning; }  // after Go
  bool hung_up() const { return state_ == State::kHungUp; }  // SimFaults::hangup_in_erase struck: nothing more is answered
  bool go_happened() const { return go_address_set_; }
  uint32_t go_address() const { return go_address_; }
  void reboot();  // back into the bootloader, waiting for autobaud (flash kept)

  const ChipInfo& chip() const { return chip_; }
  const std::vector<uint8_t>& flash() const { return flash_; }
  std::vector<uint8_t>& flash() { return flash_; }
  const SimCounters& counters() const { return counters_; }
  static const std::vector<uint8_t>& command_list();

 private:
  enum class State { kAutobaud, kCommand, kComplement, kAddress, kReadLength, kWriteData, kEraseHeader, kEraseBody, kRunning, kHungUp };
  void ack() { out_.push_back(0x79); }
  void nack();
  void start_command(uint8_t code);
  void on_address();
  void on_write_complete();
  void on_erase_complete();
  void erase_sector(std::size_t index);
  void reset();
  uint8_t* memory_at(uint32_t address, std::size_t n);  // nullptr unless all n bytes in flash or SRAM

  SimConfig cfg_;
  ChipInfo chip_;
  std::function<void(double)> sleep_ms_;
  std::vector<uint8_t> flash_, sram_;
  std::deque<uint8_t> out_;
  State state_ = State::kAutobaud;
  uint8_t code_ = 0;
  std::vector<uint8_t> buf_;
  std::size_t expect_ = 0;
  uint32_t address_ = 0;
  bool write_dropped_ = false;
  std::size_t deaf_bytes_ = 0;  // bytes lost while rebooting after an injected reset
  int current_write_ = 0;
  int erase_requests_ = 0;
  bool go_address_set_ = false;
  uint32_t go_address_ = 0;
  SimCounters counters_;
};

// A SerialPort wired straight to a SimBootloader in the same process (protocol tests, benches):
// write() hands the bytes to the device, read() returns what it answered. Nothing can arrive
// later, so a read that finds nothing sleeps its (short) timeout and returns 0.
class SimSerialPort final : public SerialPort {
 public:
  explicit SimSerialPort(SimBootloader& dev) : dev_(dev) {}
  long write(const uint8_t* data, std::size_t n, int timeout_ms) override;
  long read(uint8_t* data, std::size_t n, int timeout_ms) override;
  void flush_input() override;
  bool set_dtr(bool on) override { dtr_ = on; return true; }
  bool set_rts(bool on) override { rts_ = on; return true; }
  const std::string& name() const override { return name_; }
  bool dtr() const { return dtr_; }
  bool rts() const { return rts_; }

 private:
  SimBootloader& dev_;
  std::string name_ = "sim";
  bool dtr_ = false, rts_ = false;
};

}  // namespace softgrasp::flash
