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

#include <cstdint>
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

// What a bus saw since it was opened (softgrasp-candump and the bridge print these).
struct CanBusStats {
  uint64_t tx_frames = 0;       // frames handed to the bus
  uint64_t tx_timeouts = 0;     // send() that gave up (queue full for timeout_ms)
  uint64_t rx_frames = 0;       // frames returned by receive()
  uint64_t rx_malformed = 0;    // datagrams / lines / frames that were not a valid frame
  uint64_t rx_unsupported = 0;  // valid but not representable in CanFrame (extended ID, remote)
  uint64_t adapter_errors = 0;  // SLCAN adapter answered BEL (error) to a command
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  virtual CanStatus send(const CanFrame& f, int timeout_ms) = 0;
  // Waits up to timeout_ms (0 = poll) for one frame.
  virtual CanStatus receive(CanFrame& f, int timeout_ms) = 0;
  // A descriptor that becomes readable when receive() may have a frame, for poll(); -1 if none.
  virtual int poll_fd() const = 0;
  virtual const std::string& url() const = 0;
  // Counters since open; a bus that keeps none returns zeros.
  virtual CanBusStats stats() const { return {}; }
};

// A bus URL split into its parts (see the top of this file). parse_can_url throws InputError
// naming the URL for an unknown scheme, an empty target or a bad bitrate.
struct CanUrl {
  std::string scheme;          // "socketcan", "slcan" or "sim"
  std::string target;          // interface, device path or bus name
  long bitrate_bps = 1000000;  // slcan only
};
CanUrl parse_can_url(const std::string& url);

// Opens a bus from its URL; throws InputError naming the URL and what to fix (unknown scheme,
// no such interface, kernel without AF_CAN, adapter not answering, hub not running).
std::unique_ptr<CanBus> open_can_bus(const std::string& url);

}  // namespace softgrasp
