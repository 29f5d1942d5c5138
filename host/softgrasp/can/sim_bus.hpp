// The simulated CAN bus (`sim:NAME`): user-space, for tests and simulation, and the same bytes
// as the firmware's POSIX port (firmware/ports/posix/can_unix.c): one SLCAN line
// ("tIIILDD..\r", firmware/core/slcan.c) per datagram on Unix datagram sockets. Every node
// binds its own socket path and sends to the hub, DIR/NAME.hub, which forwards each frame to
// every other node it has heard from (can_hub.hpp, `softgrasp-canhub NAME`).
//   DIR = $SOFTGRASP_CAN_DIR, or /tmp/softgrasp-can when unset; `sim:DIR/NAME` names it inline.
//   A host client binds DIR/NAME.<pid>.<n> and announces itself with an empty datagram (again
//   at most once a second while receive() times out, so a restarted hub learns of a node that
//   only listens, and a killed hub shows as kDown); the firmware process joins with
//   `softgrasp_fw_posix --can SELF DIR/NAME.hub` (its first frame announces it).
//   Control datagrams start with '!' (never the first byte of an SLCAN frame line), see
//   can_hub.hpp; sim_hub_control() sends one and returns the hub's answer.
#pragma once

#include <memory>
#include <string>

#include "softgrasp/can/can_bus.hpp"

namespace softgrasp {

struct SimBusPaths {
  std::string dir;   // directory of the bus's sockets
  std::string name;  // bus name
  std::string hub;   // DIR/NAME.hub
};

// $SOFTGRASP_CAN_DIR, or /tmp/softgrasp-can.
std::string sim_bus_default_dir();
// Splits "NAME" or "DIR/NAME"; throws InputError(url, ...) for an empty or odd name (letters,
// digits, '_', '-', '.' only) or a path too long for a Unix socket address.
SimBusPaths sim_bus_paths(const std::string& target, const std::string& url);

// Throws InputError(url, ...) when no hub is running for that bus.
std::unique_ptr<CanBus> open_sim_bus(const std::string& target, const std::string& url);

// Sends "!<command>" to the hub of `target` ("NAME" or "DIR/NAME") from a temporary socket and
// returns the hub's one-line answer ("ok ..." or "error ..."). Throws InputError when there is
// no hub or it does not answer within timeout_ms.
std::string sim_hub_control(const std::string& target, const std::string& command, int timeout_ms = 1000);

}  // namespace softgrasp
