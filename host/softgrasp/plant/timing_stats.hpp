// What the plant measures of the chain it sits in (it sees every bus): the three timing figures
// of the issue-7 contract (/tmp/softgrasp-hil-contract.md, "softgrasp-plant"), each defined
// here once.
//
//  (a) setpoint-to-servo latency [us]: a hand_setpoints_t carries utime = wall clock at publish;
//      the first COMMAND frame on CAN heard at or after utime commits it on the hand (the bridge
//      sends its setpoint frames and a COMMAND as soon as the message reaches it; a periodic
//      COMMAND refresh between publish and that moment is taken instead, which moves the sample
//      by less than one control tick), and the first servo sync write on finger f's bus after
//      that COMMAND is the servo receiving it. One sample per message and finger:
//      t_wall(sync write on f) - utime. The COMMAND and the sync writes may be heard before the
//      message itself (the plant reads its CAN and LCM sockets in turn), hence the short
//      history of both. A message that arrives while an older one waits for its COMMAND shares
//      that COMMAND (it was committed by it too).
//  (b) control-loop period [us]: inter-arrival of sync writes on each bus (the firmware writes
//      one per servo transaction, every tick on hardware); jitter = p99 - p1 of those periods,
//      and the maximum.
//  (c) CAN bus load [%]: sum of sg_can_frame_bits_worst(dlc) (hand_protocol.h: worst-case
//      stuffing plus the interframe space) of every frame on the bus, including the plant's own
//      sensor responses, over consecutive 1 s windows (from the first frame), in % of
//      SG_CAN_BITRATE_BPS; mean and max over the complete windows.
//
// Order statistics (DurationHistogram) are exact at 1 us resolution in bounded memory: a
// histogram of 1 us bins below 2^17 us (131 ms), exact values above. Percentile p is the
// nearest-rank one: the smallest sample x such that at least ceil(p/100 n) samples are <= x
// (p = 50: the lower median). No interpolation, so a test can derive it by hand.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include <nlohmann/json.hpp>

namespace softgrasp::plant {

class DurationHistogram {
 public:
  static constexpr int64_t kBins = int64_t{1} << 17;  ///< 1 us bins: 0 .. 131071 us exact and cheap
  DurationHistogram() : bins_(static_cast<size_t>(kBins), 0u) {}
  /// Adds one duration [us]; negative ones (clocks of two hosts) count as 0 and in negatives().
  void add(int64_t us);
  int64_t count() const { return n_; }
  int64_t negatives() const { return negatives_; }
  /// Nearest-rank percentile, p in (0, 100]; 0 when empty.
  int64_t percentile(double p) const;
  int64_t median() const { return percentile(50.0); }
  int64_t min() const { return n_ ? min_ : 0; }
  int64_t max() const { return n_ ? max_ : 0; }
  double mean() const { return n_ ? static_cast<double>(sum_) / static_cast<double>(n_) : 0.0; }
  void clear();

 private:
  std::vector<uint32_t> bins_;
  std::vector<int64_t> over_;  ///< samples >= kBins, unsorted
  int64_t n_ = 0, negatives_ = 0, min_ = 0, max_ = 0, sum_ = 0;
};

/// (a): setpoint-to-servo latency. Times: `wall_us` = CLOCK_REALTIME [us since the epoch], the
/// clock of the publisher's utime.
class LatencyTracker {
 public:
  static constexpr int kFingers = 3;
  static constexpr size_t kMaxPending = 256;  ///< older messages are dropped (counted) beyond this
  void on_setpoints(int64_t utime_us, int64_t arrival_wall_us);
  void on_command_frame(int64_t wall_us);
  void on_sync_write(int finger, int64_t wall_us);
  const DurationHistogram& latency_us() const { return hist_; }
  int64_t messages() const { return messages_; }
  int64_t dropped() const { return dropped_; }

 private:
  struct Pending {
    int64_t utime_us = 0, arrival_us = 0, command_us = 0;
    bool committed = false;
    uint8_t remaining = 0;  ///< fingers still to see their sync write (bit f)
  };
  static constexpr size_t kHistory = 64;  ///< recent COMMAND / sync-write times kept (> 60 ms at 1 kHz)
  static void remember(std::deque<int64_t>& times, int64_t t);
  std::deque<Pending> pending_;
  std::deque<int64_t> recent_commands_;
  std::array<std::deque<int64_t>, kFingers> recent_sync_;
  DurationHistogram hist_;
  int64_t messages_ = 0, dropped_ = 0;
};

/// (b): inter-arrival of sync writes per bus and over all buses. Times: CLOCK_MONOTONIC [us].
class LoopPeriodTracker {
 public:
  static constexpr int kBuses = 3;
  void on_sync_write(int bus, int64_t mono_us);
  const DurationHistogram& period_us(int bus) const { return per_bus_.at(static_cast<size_t>(bus)); }
  const DurationHistogram& all_us() const { return all_; }
  int64_t sync_writes(int bus) const { return writes_.at(static_cast<size_t>(bus)); }

 private:
  std::array<DurationHistogram, kBuses> per_bus_;
  DurationHistogram all_;
  std::array<int64_t, kBuses> last_{{-1, -1, -1}};
  std::array<int64_t, kBuses> writes_{{0, 0, 0}};
};

/// (c): CAN bus load over 1 s windows. Times: CLOCK_MONOTONIC [us].
class BusLoadMeter {
 public:
  static constexpr int64_t kWindowUs = 1000000;
  /// A frame of `dlc` data bytes seen at mono_us (times must not go backwards by more than a
  /// window; a frame older than the open window is added to it).
  void on_frame(int64_t mono_us, unsigned dlc);
  /// Closes every window that ended at or before mono_us (call before reading the figures).
  void advance(int64_t mono_us);
  /// Load of each complete window [% of SG_CAN_BITRATE_BPS].
  const std::vector<double>& windows_percent() const { return windows_; }
  double mean_percent() const;
  double max_percent() const;
  int64_t frames() const { return frames_; }
  uint64_t bits() const { return total_bits_; }

 private:
  bool started_ = false;
  int64_t window_start_us_ = 0;
  uint64_t window_bits_ = 0, total_bits_ = 0;
  int64_t frames_ = 0;
  std::vector<double> windows_;
};

/// {"count", "median", "p1", "p99", "max", "mean"} of a histogram [us].
nlohmann::json histogram_json(const DurationHistogram& h);

}  // namespace softgrasp::plant
