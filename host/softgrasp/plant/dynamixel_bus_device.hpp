#pragma once
// One half-duplex Dynamixel Protocol 1.0 bus with the servos on it, as the DEVICES see it
// (ROBOTIS Dynamixel Protocol 1.0): the plant feeds it the bytes the master
// (the firmware) wrote, in any fragmentation; it parses instruction packets
//   FF FF ID LEN INSTR PARAM... CHK,  LEN = params + 2,  CHK = ~(ID + LEN + INSTR + sum) & 0xFF
// and answers with status packets  FF FF ID LEN ERR PARAM... CHK,  each stamped with the time it
// may be sent (end of the instruction + the addressed servo's return delay, addr 5 x 2 us).
//
// Rules (e-manual, Protocol 1.0):
//  - resync: bytes before FF FF are skipped; FF FF FF... keeps looking for the ID; LEN < 2 drops
//    the packet and resynchronises.
//  - checksum error: a status packet with error bit 4 from the addressed servo (no params),
//    none for broadcast (FE) or an ID nobody has; subject to the status return level as the
//    instruction byte of the packet says.
//  - status return level (16): 0 -> only PING answered; 1 -> PING and READ; 2 -> all.
//  - broadcast (FE): no status packet for any instruction (write/reg write/action/reset/sync
//    write act on every servo; a broadcast ping or read is not answered).
//  - instructions: 01 ping, 02 read(addr, len), 03 write(addr, data...), 04 reg write,
//    05 action, 06 factory reset, 83 sync write (FE; addr, L, then [id, data(L)] per servo, no
//    reply; a servo not on the bus is skipped). A wrong parameter count or an unknown
//    instruction -> error bit 6 (instruction).
//  - errors in a status packet: the servo's persistent bits (Ax12Servo::status_error) | the
//    access's bits. The status carries the ID the instruction addressed, and the level and
//    return delay in force after the instruction executed.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "softgrasp/plant/ax12_servo.hpp"

namespace softgrasp::plant {

/// A status packet and the earliest time [s] it may be put on the wire (same clock as feed()).
struct TimedReply {
  double send_at_s = 0;
  uint8_t id = 0;
  std::vector<uint8_t> bytes;
};

/// One decoded sync write (the plant measures the firmware's loop period from these).
struct SyncWriteEvent {
  double t_s = 0;        ///< time of the packet's last byte (the feed() call that completed it)
  uint8_t addr = 0, len = 0;
  std::vector<uint8_t> ids;  ///< servos addressed, in packet order
};

struct DynamixelBusCounters {
  uint64_t bytes = 0;          ///< bytes fed
  uint64_t packets = 0;        ///< complete instruction packets with a valid checksum
  uint64_t bad_packets = 0;    ///< checksum errors + bad lengths
  uint64_t bad_checksum = 0;
  uint64_t bad_length = 0;
  uint64_t skipped_bytes = 0;  ///< garbage skipped while looking for FF FF
  uint64_t pings = 0, reads = 0, writes = 0, reg_writes = 0, actions = 0, resets = 0;
  uint64_t sync_writes = 0;
  uint64_t not_for_us = 0;     ///< valid packets for an ID not on this bus
  uint64_t instruction_errors = 0;  ///< unknown instruction / wrong parameter count
  uint64_t replies = 0;        ///< status packets produced
};

class DynamixelBusDevice {
 public:
  /// baud_bps: the line rate; used only to know how long a reply occupies the wire
  /// (10 bits per byte, 8N1) in wire_time_s().
  explicit DynamixelBusDevice(double baud_bps = 1e6);

  /// Adds a servo (factory table, then the ID). Throws std::invalid_argument for a duplicate
  /// ID or an ID above 253. The reference stays valid for the device's lifetime.
  Ax12Servo& add_servo(uint8_t id, const Ax12Params& params = {});
  /// The servo whose table currently holds `id` (IDs can be rewritten on the bus), or nullptr.
  Ax12Servo* servo(uint8_t id);
  const Ax12Servo* servo(uint8_t id) const;
  size_t servo_count() const { return servos_.size(); }
  Ax12Servo& servo_at(size_t i) { return *servos_.at(i); }

  /// Bytes the master sent, the last of which arrived at now_s. Complete packets are executed
  /// in order; their replies queue up (see take_replies).
  void feed(const uint8_t* bytes, size_t n, double now_s);
  /// Moves out every queued reply (in order, with its send time) - the plant writes each to
  /// the line at (or after) send_at_s.
  std::vector<TimedReply> take_replies();
  /// Moves out the replies whose send_at_s <= now_s, leaves the others queued.
  std::vector<TimedReply> take_due_replies(double now_s);
  bool has_replies() const { return !queue_.empty(); }
  /// Time [s] a packet of n bytes occupies the line at this baud (10 bits/byte).
  double wire_time_s(size_t n) const { return 10.0 * (double)n / baud_bps_; }

  const DynamixelBusCounters& counters() const { return counters_; }
  /// Called once for every sync write, when its last byte arrives.
  void set_sync_write_hook(std::function<void(const SyncWriteEvent&)> hook) { sync_hook_ = std::move(hook); }
  /// The times [s] of the last sync writes (at most `capacity` kept, oldest dropped; 0 keeps none).
  void keep_sync_write_times(size_t capacity) { sync_keep_ = capacity; }
  const std::vector<double>& sync_write_times() const { return sync_times_; }
  /// Drops a half-received packet (e.g. after the line was re-opened).
  void reset_parser();

 private:
  void on_packet(uint8_t id, uint8_t instr, const uint8_t* params, size_t n, double now_s);
  void on_bad_checksum(uint8_t id, uint8_t instr, double now_s);
  void reply(Ax12Servo& s, uint8_t id, uint8_t instr, uint8_t err, const uint8_t* params, size_t n, double now_s);

  double baud_bps_;
  std::vector<std::unique_ptr<Ax12Servo>> servos_;
  std::vector<TimedReply> queue_;
  DynamixelBusCounters counters_;
  std::function<void(const SyncWriteEvent&)> sync_hook_;
  size_t sync_keep_ = 0;
  std::vector<double> sync_times_;
  // parser
  enum class St { kHdr1, kHdr2, kId, kLen, kInstr, kParams, kChk } st_ = St::kHdr1;
  uint8_t id_ = 0, len_ = 0, instr_ = 0, sum_ = 0;
  std::vector<uint8_t> params_;
};

/// Builds a status packet FF FF ID LEN ERR PARAM... CHK (exposed for tests and tools).
std::vector<uint8_t> dxl_status_packet(uint8_t id, uint8_t err, const uint8_t* params, size_t n);

}  // namespace softgrasp::plant
