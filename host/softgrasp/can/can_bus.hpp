// Host access to a classic CAN bus behind one small interface, opened from a URL:
//   socketcan:IFACE   Linux SocketCAN (real CAN controllers; needs AF_CAN in the kernel)
//   slcan:DEVICE[@BITRATE]  a Lawicel/SLCAN USB-CAN adapter (CANable style) on a serial port,
//                     through libserialport (serial/serial_port.hpp); BITRATE in bit/s, default 1000000
//   sim:NAME          the user-space virtual bus of tests and simulation: Unix datagram sockets
//                     through the hub process `softgrasp-canhub NAME`; one SLCAN line per
//                     datagram, the same bytes as the firmware's POSIX port (firmware/ports/posix)
// Frames are the firmware's own sg_can_frame_t (firmware/core/include/softgrasp_fw/hand_protocol.h):
// one definition of a CAN frame on both sides of the bus.
#pragma once

#include <memory>
#include <string>

#include "softgrasp_fw/hand_protocol.h"

namespace softgrasp {

using CanFrame = sg_can_frame_t;

enum class CanStatus {
  kOk,
  kTimeout,    // nothing arrived / could not be queued within the timeout
  kMalformed,  // something arrived that is not a frame (counted, then dropped)
  kDown,       // the bus or adapter went away (hub gone, adapter unplugged); reopen to recover
};

const char* to_string(CanStatus s);

class CanBus {
 public:
  virtual ~CanBus() = default;
  virtual CanStatus send(const CanFrame& f, int timeout_ms) = 0;
  // Waits up to timeout_ms (0 = poll) for one frame.
  virtual CanStatus receive(CanFrame& f, int timeout_ms) = 0;
  // A descriptor that becomes readable when receive() may have a frame, for poll(); -1 if none.
  virtual int poll_fd() const = 0;
  virtual const std::string& url() const = 0;
};

// Opens a bus from its URL; throws InputError naming the URL and what to fix (unknown scheme,
// no such interface, kernel without AF_CAN, adapter not answering, hub not running).
std::unique_ptr<CanBus> open_can_bus(const std::string& url);

}  // namespace softgrasp
