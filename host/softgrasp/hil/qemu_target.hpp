// The ARM image of the firmware (build/firmware/softgrasp-qemu.elf, firmware/firmware.mk) in
// qemu-system-arm -M netduinoplus2 (an emulated STM32F405, docs/qemu.md) as the HIL
// target (firmware_target.hpp):
//   qemu-system-arm -M netduinoplus2 -display none -monitor none -kernel ELF
//     -chardev socket,id=sN,path=CAN_DIR/qemu-sN.sock,server=on,wait=on -serial chardev:sN  (N = 0..3)
// serial0 (USART1) carries the hand's CAN frames as SLCAN lines (port_qemu.c); serial1..3
// (USART2, USART3, UART4) are the three fingers' Dynamixel buses. All four are Unix-socket
// chardevs that QEMU waits on (server=on,wait=on), so nothing the firmware sends at boot is lost
// and no byte sits in QEMU's one-second pty reconnect poll (both happen with `-serial pty`,
// seen with QEMU 7.2). One relay thread, started by start() and joined by stop(), then moves:
//   serial0 <-> the sim CAN hub as one node (can_serial_relay.hpp: the hand's acceptance
//                filters, a bounded queue, at most a few lines in flight on the slow USART);
//   serialN <-> a pseudo-terminal pair per finger (posix_openpt): the plant opens the slave
//                path of servo_paths()[f] as its serial line. The relay holds the slave open
//                itself in raw mode (cfmakeraw), so the line discipline never echoes the
//                firmware's packets back and the master never reads EIO while the plant has
//                it closed; bytes nobody reads (the plant not started yet: no progress for
//                100 ms, or the 4 KiB pty buffer full) are dropped and counted, as on a bus with
//                no device attached.
// Why a thread in the orchestrator and not a separate `softgrasp-canhub-serial` process: the
// relay lives and dies with the QEMU process it serves (one stop() for both, no third process
// to supervise, no readiness protocol between them), and the orchestrator reads its counters and
// latency figures directly for the report (relay_stats()).
// Ready: the firmware's first STATUS or HAND_HB frame decoded from serial0 (within 10 s).
// QEMU runs under nice -5 (and the relay thread at the same priority) when permitted: the
// emulated MCU keeps wall-clock time, a starved emulator loses ticks and USART throughput.
// QEMU is spawned by hil::Process (own process group, stdout/stderr in DIR/qemu.out, .err);
// stop() writes the relay's counters and latency figures to DIR/relay.json.
#pragma once

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "softgrasp/hil/can_serial_relay.hpp"
#include "firmware/ports/qemu/port_bounds.h"
#include "softgrasp/hil/firmware_target.hpp"
#include "softgrasp/hil/process.hpp"

namespace softgrasp::hil {

struct ServoLineStats {
  uint64_t to_plant = 0;       // bytes the firmware sent on this bus, handed to the pty
  uint64_t to_guest = 0;       // bytes the plant sent, handed to QEMU
  uint64_t dropped = 0;        // firmware bytes the pty could not take or nobody read for 100 ms
};

class QemuTarget final : public FirmwareTarget {
 public:
  /// build_dir: where firmware/softgrasp-qemu.elf is. qemu-system-arm is looked up on PATH.
  explicit QemuTarget(std::string build_dir, CanSerialRelayOptions relay = {});
  ~QemuTarget() override;

  void start(const FirmwareLaunch& launch) override;
  std::vector<std::string> servo_paths() const override { return paths_; }
  bool alive() override;
  void stop() override;
  std::string name() const override { return "qemu"; }
  bool timing_is_real() const override { return false; }
  double ft_silent_s() const override { return SG_QEMU_FT_SILENT_MS / 1000.0; }
  double servo_reply_timeout_s() const override { return SG_QEMU_SERVO_REPLY_TIMEOUT_MS / 1000.0; }
  /// 25 Hz: COMMAND and six setpoint frames per period fit the USART link's ~20 KiB/s with
  /// the F/T answers (port_qemu.c widens the stale bounds to match).
  double setpoint_period_s() const override { return 0.04; }

  CanSerialRelayStats relay_stats() const;
  std::vector<ServoLineStats> servo_stats() const;
  const std::string& elf_path() const { return elf_; }
  /// The QEMU process id while it runs (-1 before start and after stop).
  pid_t pid() const { return proc_.pid(); }
  /// Path of qemu-system-arm on PATH, "" when it is not installed.
  static std::string find_qemu();
  /// The command line: the machine, the image, one waiting Unix-socket chardev per serial port
  /// (behind /usr/bin/nice -n -5 when that exists).
  static std::vector<std::string> qemu_command(const std::string& qemu, const std::string& elf,
                                               const std::vector<std::string>& sockets);

 private:
  void run_relay();
  // DIR/relay.json: the relay's counters and latency figures (written by stop()).
  void write_relay_report(const std::string& path) const;
  void close_all();

  std::string build_dir_, elf_;
  CanSerialRelayOptions relay_opt_;
  Process proc_;
  std::string dir_;
  std::vector<std::string> sock_paths_, paths_;
  int sock_[4] = {-1, -1, -1, -1};
  int master_[3] = {-1, -1, -1}, slave_[3] = {-1, -1, -1};
  std::unique_ptr<CanSerialRelay> relay_;
  CanSerialRelayStats last_stats_;  // the relay's figures when it was stopped
  bool servo_closed_[3] = {false, false, false};
  struct ServoBacklog {
    uint64_t written = 0;                            // bytes written to the master so far
    std::deque<std::pair<uint64_t, int64_t>> writes;  // (written after a write, its time [us]) not yet read
  };
  ServoBacklog backlog_[3];
  void flush_if_unread(int f, size_t written, int64_t now);
  mutable std::mutex mu_;  // guards relay_ stats reads against the thread, and servo_
  std::vector<ServoLineStats> servo_ = std::vector<ServoLineStats>(3);
  std::thread th_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> ready_{false};
};

}  // namespace softgrasp::hil
