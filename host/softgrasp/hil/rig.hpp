// The simulated hand as processes: what a hardware-in-the-loop scenario and `softgrasp-hil
// --serve` both stand up, in this order (the topology of the HIL contract):
//   softgrasp-canhub hil --dir CAN --log DIR/can.log      the sim CAN bus
//   the firmware target (firmware_target.hpp)             joins the bus, opens the servo lines
//   softgrasp-plant --servo P0 P1 P2 --can sim:hil ...     the hand's hardware and the object,
//                                                         placed where the plan needs it
//   softgrasp-bridge --can sim:CAN/hil                    LCM <-> CAN
//   softgrasp log DIR/hil.lcmlog                          the LCM log
// Must run where LCM udpm is private (a network namespace: process.hpp's NetNamespace).
#pragma once

#include <memory>
#include <string>

#include "softgrasp/hil/firmware_target.hpp"
#include "softgrasp/hil/placement.hpp"
#include "softgrasp/hil/process.hpp"

namespace softgrasp::hil {

struct RigConfig {
  std::string bin_dir;     // softgrasp, softgrasp-canhub, -bridge, -plant, softgrasp_fw_posix
  std::string build_dir;   // for the QEMU target (firmware/softgrasp-qemu.elf)
  std::string target = "posix";
  std::string dir;         // where the processes' output, the CAN log and the LCM log go
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  uint64_t seed = 1;       // the hub's faults and the plant's noise
};

/// The processes, stopped in reverse start order by stop() or the destructor (on every path).
class Rig {
 public:
  Rig() = default;
  ~Rig() { stop(); }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  /// Starts them all for the plan at plan_path, its object at `placement`; returns when the
  /// plant said it is ready and the bridge and the logger run. Throws std::runtime_error naming
  /// the process that failed and what it said.
  void start(const RigConfig& cfg, const std::string& plan_path, const Placement& placement);
  /// Stops everything: the logger with SIGINT (it closes its log), the rest with SIGTERM.
  void stop();

  /// Kills the bridge (SIGKILL: a crash, not a shutdown) / starts it again, its output in
  /// DIR/TAG.out and .err.
  void kill_bridge();
  void restart_bridge(const std::string& tag);

  /// True while every process runs; else false and *who names the first one that stopped.
  bool alive(std::string* who);

  FirmwareTarget& target() { return *target_; }
  bool has_target() const { return target_ != nullptr; }
  /// The sim bus's control socket name (sim_hub_control) and the LCM log's path.
  std::string bus_path() const { return can_dir_ + "/" + bus_; }
  const std::string& lcm_log() const { return lcm_log_; }

 private:
  RigConfig cfg_;
  std::string can_dir_, bus_ = "hil", lcm_log_, refresh_ms_;
  ProcessGroup group_;
  Process* hub_ = nullptr;
  Process* plant_ = nullptr;
  Process* bridge_ = nullptr;
  Process* logger_ = nullptr;
  std::unique_ptr<FirmwareTarget> target_;
  bool stopped_ = false;
};

}  // namespace softgrasp::hil
