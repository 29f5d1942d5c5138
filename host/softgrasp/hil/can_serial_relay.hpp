// One CAN node whose controller sits at the far end of a byte stream carrying SLCAN lines
// (firmware/core/slcan.c): the QEMU build of the hand, whose CAN frames travel over USART1
// (serial0, firmware/ports/qemu/port_qemu.c) because no Cortex-M machine of QEMU has a CAN
// controller (docs/qemu.md). The relay joins that stream to a host CanBus (the sim
// hub) as a single node:
//   guest -> bus  every complete line is decoded by the firmware's own parser and sent at once;
//                 a frame the bus cannot take yet (the hub's socket queue full) is retried in
//                 order on the next steps, as a bxCAN retransmits until it wins the bus, and is
//                 lost (counted) only when kToBusBacklog frames wait;
//   bus -> guest  only frames the hand's bxCAN acceptance filters pass (sg_can_hand_accepts(),
//                 hand_protocol.h, the same constants port_stm32f4.c programs into the filter
//                 banks) are queued, encoded and written, with at most `in_flight_lines` lines
//                 written but not yet taken by the guest. The emulated USART moves only tens of
//                 KiB/s; a stream socket would otherwise buffer ~200 KiB, i.e. seconds of stale
//                 setpoints. Frames wait in a bounded queue (the controller's receive FIFO plus
//                 what the wire holds); when it is full the oldest frame is dropped and counted,
//                 as an overrun of a real controller loses frames, never the bus.
// How much the guest has taken is read with SIOCOUTQ on the Unix stream socket (bytes of the
// socket buffers the peer has not consumed yet, charged per written skb: one line per write,
// so the count of unconsumed lines is outq / truesize-of-one-line, calibrated on the first
// write into an empty socket). A frame's latency is from its arrival from the bus to the moment
// the guest has taken its last byte; the relay keeps the last kLatencySamples of them.
// No threads inside: the owner polls fds() and calls step() (qemu_target.cpp runs it on its
// own thread together with the servo lines).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp_fw/slcan.h"

namespace softgrasp::hil {

// The defaults bound the age of a frame when it reaches the guest: at most max_age_ms in the
// queue plus 8 lines in flight (0.3-2 ms per 22-byte line, bench_qemu_relay), well inside the
// firmware's 100 ms setpoint-stale bound even when a starved emulator takes only a few hundred
// frames a second (a bound in frames alone would let the age grow as the rate falls); a frame
// that has waited longer is dropped when its turn comes (counted as expired): the firmware gets
// the newer ones instead.
struct CanSerialRelayOptions {
  size_t queue_frames = 64;     // bus -> guest frames waiting (drop-oldest beyond)
  size_t in_flight_lines = 8;   // lines written to the stream but not taken by the guest yet
  int max_age_ms = 40;          // a queued frame older than this is dropped (0 = no bound)
  int send_timeout_ms = 1;      // per attempt to the bus; a frame not taken is retried next step
};

struct CanSerialRelayStats {
  uint64_t guest_frames = 0;       // frames decoded from the guest's lines
  uint64_t guest_malformed = 0;    // guest lines the SLCAN parser rejected
  uint64_t bus_tx_failures = 0;    // guest frames lost: retry backlog full or bus down
  uint64_t bus_tx_retries = 0;     // attempts the bus refused (queue full), retried later
  uint64_t bus_frames = 0;         // frames received from the bus
  uint64_t filtered = 0;           // ... refused by the acceptance filters (never sent to the guest)
  uint64_t to_guest = 0;           // frames written to the guest
  uint64_t taken_by_guest = 0;     // ... of which the guest has taken every byte
  uint64_t overruns = 0;           // accepted frames dropped because the queue was full
  uint64_t expired = 0;            // accepted frames dropped after max_age_ms in the queue
  uint64_t bytes_to_guest = 0;
  uint64_t bytes_from_guest = 0;
  uint64_t hand_frames = 0;        // guest frames with the hand's STATUS or HAND_HB ID
  bool stream_closed = false;      // the guest's end of the stream has gone (EOF / error)
  bool bus_down = false;           // the bus said kDown (not reopened here)
  // bus -> taken-by-guest latency over the kept samples [us]; -1 without samples
  double latency_median_us = -1, latency_p99_us = -1, latency_max_us = -1;
  size_t latency_samples = 0;
  // the truesize of one line's skb seen by SIOCOUTQ (0 = not calibrated / not available)
  long line_truesize = 0;
};

class CanSerialRelay {
 public:
  static constexpr size_t kLatencySamples = 1 << 16;
  static constexpr size_t kToBusBacklog = 256;

  /// stream_fd: a connected, non-blocking byte stream (the relay does not own it).
  CanSerialRelay(int stream_fd, std::unique_ptr<CanBus> bus, CanSerialRelayOptions opt = {});

  /// The descriptors to poll for input: the stream and the bus (when it has one).
  std::vector<int> fds() const;
  /// The longest the owner may sleep before step() must run again [us]: lines in flight are
  /// checked every 200 us (the resolution of the latency figures; a line takes ~0.3-0.5 ms
  /// through the emulated USART), otherwise 20 ms.
  int poll_timeout_us() const;
  /// Moves everything that is waiting, both ways; never blocks longer than the bus's send
  /// timeout per frame. now_us: monotonic microseconds.
  void step(int64_t now_us);

  /// Counters and latency figures (sorts the kept samples: not for every step).
  CanSerialRelayStats stats() const;
  /// Counters only (no latency figures), cheap.
  const CanSerialRelayStats& counters() const { return st_; }
  /// Called with every frame decoded from the guest (before it goes to the bus).
  void set_guest_frame_hook(void (*hook)(void* ctx, const CanFrame& f), void* ctx) {
    hook_ = hook;
    hook_ctx_ = ctx;
  }

 private:
  struct Pending {
    CanFrame frame;
    int64_t t_us;  // arrival from the bus
  };
  struct InFlight {
    int64_t t_us;  // arrival from the bus
  };
  void read_guest(int64_t now_us);
  void send_to_bus();
  void read_bus(int64_t now_us);
  void account_taken(int64_t now_us);
  void write_guest(int64_t now_us);
  long outq() const;  // SIOCOUTQ, -1 when unavailable

  int fd_;
  std::unique_ptr<CanBus> bus_;
  CanSerialRelayOptions opt_;
  sg_slcan_parser_t parser_{};
  std::deque<Pending> queue_;
  std::deque<CanFrame> to_bus_;  // guest frames waiting for the bus
  std::deque<InFlight> in_flight_;
  std::vector<uint32_t> latency_us_;  // ring of the last kLatencySamples
  size_t latency_next_ = 0;
  CanSerialRelayStats st_;
  void (*hook_)(void*, const CanFrame&) = nullptr;
  void* hook_ctx_ = nullptr;
};

}  // namespace softgrasp::hil
