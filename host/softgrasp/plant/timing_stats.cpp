#include "softgrasp/plant/timing_stats.hpp"

#include <algorithm>
#include <cmath>

#include "softgrasp_fw/hand_protocol.h"

namespace softgrasp::plant {

void DurationHistogram::add(int64_t us) {
  if (us < 0) {
    ++negatives_;
    us = 0;
  }
  if (us < kBins)
    ++bins_[static_cast<size_t>(us)];
  else
    over_.push_back(us);
  if (n_ == 0 || us < min_) min_ = us;
  if (n_ == 0 || us > max_) max_ = us;
  sum_ += us;
  ++n_;
}

int64_t DurationHistogram::percentile(double p) const {
  if (n_ == 0) return 0;
  p = std::clamp(p, 0.0, 100.0);
  // Nearest rank: the rank-th smallest sample, rank = ceil(p n / 100) in [1, n].
  int64_t rank = static_cast<int64_t>(std::ceil(p / 100.0 * static_cast<double>(n_) - 1e-9));
  rank = std::clamp<int64_t>(rank, 1, n_);
  int64_t seen = 0;
  // Below kBins the bins are walked from the minimum; above, the exact overflow values sorted.
  const int64_t hi = std::min<int64_t>(max_, kBins - 1);
  for (int64_t v = min_; v <= hi; ++v) {
    seen += bins_[static_cast<size_t>(v)];
    if (seen >= rank) return v;
  }
  std::vector<int64_t> over = over_;
  std::sort(over.begin(), over.end());
  return over.at(static_cast<size_t>(rank - seen - 1));
}

void DurationHistogram::clear() {
  std::fill(bins_.begin(), bins_.end(), 0u);
  over_.clear();
  n_ = negatives_ = min_ = max_ = sum_ = 0;
}

void LatencyTracker::on_setpoints(int64_t utime_us, int64_t arrival_wall_us) {
  ++messages_;
  if (pending_.size() >= kMaxPending) {
    pending_.pop_front();
    ++dropped_;
  }
  Pending p;
  p.utime_us = utime_us;
  p.arrival_us = arrival_wall_us;
  p.remaining = (1u << kFingers) - 1u;
  // The plant may take the COMMAND from its CAN socket before the message from its LCM socket
  // (both become readable within microseconds): the committing COMMAND can already be in the
  // recent history, and so can the sync writes after it.
  for (const int64_t c : recent_commands_)
    if (c >= utime_us) {
      p.committed = true;
      p.command_us = c;
      break;
    }
  if (p.committed)
    for (int f = 0; f < kFingers; ++f)
      for (const int64_t w : recent_sync_[static_cast<size_t>(f)])
        if (w >= p.command_us) {
          hist_.add(w - p.utime_us);
          p.remaining = static_cast<uint8_t>(p.remaining & ~(1u << f));
          break;
        }
  if (p.remaining != 0) pending_.push_back(p);
}

void LatencyTracker::on_command_frame(int64_t wall_us) {
  remember(recent_commands_, wall_us);
  for (Pending& p : pending_)
    if (!p.committed && p.utime_us <= wall_us) {
      p.committed = true;
      p.command_us = wall_us;
    }
}

void LatencyTracker::on_sync_write(int finger, int64_t wall_us) {
  if (finger < 0 || finger >= kFingers) return;
  remember(recent_sync_[static_cast<size_t>(finger)], wall_us);
  const uint8_t bit = static_cast<uint8_t>(1u << finger);
  for (Pending& p : pending_)
    if (p.committed && p.command_us <= wall_us && (p.remaining & bit)) {
      hist_.add(wall_us - p.utime_us);
      p.remaining = static_cast<uint8_t>(p.remaining & ~bit);
    }
  while (!pending_.empty() && pending_.front().committed && pending_.front().remaining == 0) pending_.pop_front();
}

void LatencyTracker::remember(std::deque<int64_t>& times, int64_t t) {
  times.push_back(t);
  if (times.size() > kHistory) times.pop_front();
}

void LoopPeriodTracker::on_sync_write(int bus, int64_t mono_us) {
  if (bus < 0 || bus >= kBuses) return;
  const size_t b = static_cast<size_t>(bus);
  ++writes_[b];
  if (last_[b] >= 0) {
    per_bus_[b].add(mono_us - last_[b]);
    all_.add(mono_us - last_[b]);
  }
  last_[b] = mono_us;
}

void BusLoadMeter::advance(int64_t mono_us) {
  if (!started_) return;
  while (mono_us >= window_start_us_ + kWindowUs) {
    windows_.push_back(100.0 * static_cast<double>(window_bits_) / static_cast<double>(SG_CAN_BITRATE_BPS) *
                       (1e6 / static_cast<double>(kWindowUs)));
    window_bits_ = 0;
    window_start_us_ += kWindowUs;
  }
}

void BusLoadMeter::on_frame(int64_t mono_us, unsigned dlc) {
  if (!started_) {
    started_ = true;
    window_start_us_ = mono_us;
  }
  advance(mono_us);
  const uint32_t bits = sg_can_frame_bits_worst(std::min(dlc, 8u));
  window_bits_ += bits;
  total_bits_ += bits;
  ++frames_;
}

double BusLoadMeter::mean_percent() const {
  if (windows_.empty()) return 0.0;
  double s = 0.0;
  for (double w : windows_) s += w;
  return s / static_cast<double>(windows_.size());
}

double BusLoadMeter::max_percent() const {
  double m = 0.0;
  for (double w : windows_) m = std::max(m, w);
  return m;
}

nlohmann::json histogram_json(const DurationHistogram& h) {
  return {{"count", h.count()},       {"median", h.median()}, {"p1", h.percentile(1.0)},
          {"p99", h.percentile(99.0)}, {"max", h.max()},       {"mean", h.mean()}};
}

}  // namespace softgrasp::plant
