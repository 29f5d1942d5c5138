// SocketCAN backend: a raw AF_CAN socket (CAN_RAW) bound to one interface, Linux's own CAN
// stack (can0 on a real controller, vcan0 for a virtual one). Builds everywhere; on a kernel
// without AF_CAN, opening says so and points at slcan: and sim:.
#pragma once

#include <memory>
#include <string>

#include "softgrasp/can/can_bus.hpp"

namespace softgrasp {

// Throws InputError(url, ...) for a kernel without AF_CAN (EAFNOSUPPORT), an unknown interface
// or a permission problem.
std::unique_ptr<CanBus> open_socketcan_bus(const std::string& iface, const std::string& url);

// Empty when this kernel can open CAN_RAW sockets, otherwise why not (for tests that skip).
std::string socketcan_unavailable_reason();

}  // namespace softgrasp
