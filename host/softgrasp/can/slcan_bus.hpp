// SLCAN backend: a Lawicel/SLCAN USB-CAN adapter (CANable style) on a serial port, through
// libserialport (serial/serial_port.hpp, 8N1; on USB CDC adapters the baud rate is nominal).
// Opening sends C (close, in case the adapter was left open), S<n> for the bit rate, O (open)
// and needs a CR for S and O (BEL = refused). Frames travel as "tIIILDD..\r" lines
// (firmware/core/slcan.c, the one SLCAN codec of the project); the adapter's acks (CR, z, Z)
// are consumed, BEL counted as an adapter error, extended (T) and remote (r/R) frames counted
// as unsupported, anything else as malformed (Lawicel's ASCII protocol; docs/can.md).
#pragma once

#include <memory>
#include <string>

#include "softgrasp/can/can_bus.hpp"

namespace softgrasp {

class SerialPort;
struct SerialPortInfo;

// S-code (0..8) of a bit rate: 10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M; -1 otherwise.
int slcan_bitrate_code(long bitrate_bps);

// Opens DEVICE through libserialport and initialises the adapter; throws InputError(url, ...)
// for a missing or busy device, an adapter that does not answer or refuses the bit rate.
std::unique_ptr<CanBus> open_slcan_bus(const std::string& device, long bitrate_bps, const std::string& url);
// Same on an already open port.
std::unique_ptr<CanBus> open_slcan_bus(std::unique_ptr<SerialPort> port, long bitrate_bps, const std::string& url);

// The bit/s of SLCAN text the adapter's serial line carries toward the host at the hand's
// nominal traffic (hand_protocol.h, sg_nominal_traffic): every frame the host does not send as
// "tIIIL" + 2 hex digits per byte + CR (6 + 2 DLC characters), and "z" CR for each frame it
// sends, at 10 bits a character (8N1). About 465 kbit/s: a USB adapter (CDC, its baud rate
// nominal) carries it; a UART-attached one at 115200 bit/s cannot.
double slcan_nominal_rx_bps();
// "" for a USB adapter; otherwise, when 8N1 at `baud` carries less than slcan_nominal_rx_bps(),
// a warning saying how much is needed and what to use instead (issue 19 item 7).
std::string slcan_capacity_warning(const SerialPortInfo& port, long baud);

}  // namespace softgrasp
