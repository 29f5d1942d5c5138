// The firmware under test in a hardware-in-the-loop run, behind one small interface so the
// orchestrator does not care whether it is the POSIX process (firmware/ports/posix) or the ARM
// image in QEMU (firmware/ports/qemu): both join the sim CAN bus and expose one serial line per
// finger's servo bus, which the plant opens as the servos' side.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace softgrasp::hil {

struct FirmwareLaunch {
  std::string dir;       // scratch directory of the run (sockets, logs of the process)
  std::string can_dir;   // the sim bus's socket directory (sim_bus.hpp)
  std::string bus_name;  // the sim bus's name: the hub is can_dir/bus_name.hub
};

class FirmwareTarget {
 public:
  virtual ~FirmwareTarget() = default;
  /// Starts the firmware; returns when it is ready (its servo lines exist and it has joined the
  /// bus). Throws std::runtime_error naming what failed (binary missing, no ready line in time).
  virtual void start(const FirmwareLaunch& launch) = 0;
  /// Paths of the three servo-bus serial lines (finger 0..2), valid after start().
  virtual std::vector<std::string> servo_paths() const = 0;
  /// True while the process runs.
  virtual bool alive() = 0;
  /// Stops the process (SIGTERM, then SIGKILL after 2 s) and reaps it; idempotent.
  virtual void stop() = 0;
  /// "posix" or "qemu".
  virtual std::string name() const = 0;
  /// Timing assertions apply (false under QEMU: its wall clock is emulated, 3-30 % off).
  virtual bool timing_is_real() const = 0;
  /// How often the host should send COMMAND with the setpoints [s]: the hand's nominal 10 ms, or
  /// longer when the link carries fewer frames (QEMU's USART-carried CAN, ~1000 frames/s at
  /// best); the bridge's refresh and the runner's publish rate follow it.
  virtual double setpoint_period_s() const { return 0.01; }
  /// The port's bounds the fault scenarios are judged by (firmware/ports/*/port_bounds.h): a
  /// sensor is silent after ft_silent_s without a sample; a servo's reply is late after
  /// servo_reply_timeout_s.
  virtual double ft_silent_s() const = 0;
  virtual double servo_reply_timeout_s() const = 0;
};

/// build/bin/softgrasp_fw_posix --can DIR/fw.sock HUB --ptys (helper "hil").
std::unique_ptr<FirmwareTarget> make_posix_target(const std::string& bin_dir);
/// qemu-system-arm -M netduinoplus2 with build/firmware/softgrasp-qemu.elf, serial0 relayed to
/// the hub, serial1..3 on ptys (helper "qemu").
std::unique_ptr<FirmwareTarget> make_qemu_target(const std::string& build_dir);

}  // namespace softgrasp::hil
