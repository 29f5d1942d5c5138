// SLCAN byte stream <-> CanBus relay (see can_serial_relay.hpp).
#include "softgrasp/hil/can_serial_relay.hpp"

#include <linux/sockios.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace softgrasp::hil {

CanSerialRelay::CanSerialRelay(int stream_fd, std::unique_ptr<CanBus> bus, CanSerialRelayOptions opt)
    : fd_(stream_fd), bus_(std::move(bus)), opt_(opt) {
  sg_slcan_parser_reset(&parser_);
  if (opt_.queue_frames == 0) opt_.queue_frames = 1;
  if (opt_.in_flight_lines == 0) opt_.in_flight_lines = 1;
  latency_us_.reserve(kLatencySamples);
}

std::vector<int> CanSerialRelay::fds() const {
  std::vector<int> v;
  if (!st_.stream_closed) v.push_back(fd_);
  if (bus_ && bus_->poll_fd() >= 0) v.push_back(bus_->poll_fd());
  return v;
}

int CanSerialRelay::poll_timeout_us() const {
  return (!in_flight_.empty() || !queue_.empty() || !to_bus_.empty()) ? 200 : 20000;
}

long CanSerialRelay::outq() const {
  int n = 0;
  if (::ioctl(fd_, SIOCOUTQ, &n) != 0) return -1;
  return n;
}

void CanSerialRelay::step(int64_t now_us) {
  read_guest(now_us);
  send_to_bus();
  read_bus(now_us);
  account_taken(now_us);
  write_guest(now_us);
}

void CanSerialRelay::read_guest(int64_t /*now_us*/) {
  if (st_.stream_closed) return;
  uint8_t buf[4096];
  for (int round = 0; round < 16; ++round) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      st_.stream_closed = true;
      return;
    }
    if (n < 0) return;
    st_.bytes_from_guest += static_cast<uint64_t>(n);
    for (ssize_t i = 0; i < n; ++i) {
      CanFrame f{};
      const sg_slcan_rx_t r = sg_slcan_feed(&parser_, buf[i], &f);
      if (r == SG_SLCAN_ERROR) ++st_.guest_malformed;
      if (r != SG_SLCAN_FRAME) continue;
      ++st_.guest_frames;
      if (f.id == SG_ID_STATUS || f.id == SG_ID_HAND_HB) ++st_.hand_frames;
      if (hook_) hook_(hook_ctx_, f);
      if (!bus_ || st_.bus_down || to_bus_.size() >= kToBusBacklog) { ++st_.bus_tx_failures; continue; }
      to_bus_.push_back(f);
    }
    send_to_bus();
    if (static_cast<size_t>(n) < sizeof buf) return;
  }
}

void CanSerialRelay::send_to_bus() {
  while (!to_bus_.empty()) {
    if (!bus_ || st_.bus_down) {
      st_.bus_tx_failures += to_bus_.size();
      to_bus_.clear();
      return;
    }
    const CanStatus s = bus_->send(to_bus_.front(), opt_.send_timeout_ms);
    if (s == CanStatus::kTimeout) { ++st_.bus_tx_retries; return; }  // in order: the rest waits too
    if (s == CanStatus::kDown) { st_.bus_down = true; continue; }
    if (s != CanStatus::kOk) ++st_.bus_tx_failures;  // kMalformed: cannot happen for a decoded frame
    to_bus_.pop_front();
  }
}

void CanSerialRelay::read_bus(int64_t now_us) {
  if (!bus_ || st_.bus_down) return;
  for (int k = 0; k < 1024; ++k) {  // bounded: a flooding bus cannot starve the guest direction
    CanFrame f{};
    const CanStatus s = bus_->receive(f, 0);
    if (s == CanStatus::kDown) { st_.bus_down = true; return; }
    if (s == CanStatus::kMalformed) continue;
    if (s != CanStatus::kOk) return;
    ++st_.bus_frames;
    if (!sg_can_hand_accepts(f.id)) { ++st_.filtered; continue; }
    if (queue_.size() >= opt_.queue_frames) {
      queue_.pop_front();
      ++st_.overruns;
    }
    queue_.push_back({f, now_us});
  }
}

void CanSerialRelay::account_taken(int64_t now_us) {
  if (in_flight_.empty()) return;
  const long q = outq();
  size_t unconsumed = 0;
  if (q > 0 && st_.line_truesize > 0) unconsumed = static_cast<size_t>((q + st_.line_truesize - 1) / st_.line_truesize);
  else if (q > 0) unconsumed = in_flight_.size();  // not calibrated yet: nothing known taken
  // q < 0 (no SIOCOUTQ): every written line counts as taken at once
  while (in_flight_.size() > unconsumed) {
    const int64_t d = std::max<int64_t>(0, now_us - in_flight_.front().t_us);
    const uint32_t v = static_cast<uint32_t>(std::min<int64_t>(d, UINT32_MAX));
    if (latency_us_.size() < kLatencySamples) latency_us_.push_back(v);
    else latency_us_[latency_next_] = v;
    latency_next_ = (latency_next_ + 1) % kLatencySamples;
    in_flight_.pop_front();
    ++st_.taken_by_guest;
  }
}

void CanSerialRelay::write_guest(int64_t now_us) {
  if (st_.stream_closed) return;
  while (!queue_.empty() && in_flight_.size() < opt_.in_flight_lines) {
    if (opt_.max_age_ms > 0 && now_us - queue_.front().t_us > int64_t{opt_.max_age_ms} * 1000) {
      queue_.pop_front();
      ++st_.expired;
      continue;
    }
    char line[SG_SLCAN_MAX_LINE];
    const size_t n = sg_slcan_encode(&queue_.front().frame, line, sizeof line);
    if (n == 0) { queue_.pop_front(); continue; }  // cannot happen for a frame the bus returned
    const bool empty_before = in_flight_.empty() && st_.line_truesize == 0 && outq() == 0;
    // One line per write: a stream socket keeps each write as one buffer, which is what the
    // SIOCOUTQ accounting counts. A short line (at most 21 bytes) is written whole or not at all
    // unless the socket buffer is nearly full, which the in-flight bound prevents.
    const ssize_t w = ::write(fd_, line, n);
    if (w < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      st_.stream_closed = true;
      return;
    }
    st_.bytes_to_guest += static_cast<uint64_t>(w);
    ++st_.to_guest;
    in_flight_.push_back({queue_.front().t_us});
    queue_.pop_front();
    if (empty_before) {
      const long q = outq();
      if (q > 0) st_.line_truesize = q;
    }
  }
}

CanSerialRelayStats CanSerialRelay::stats() const {
  CanSerialRelayStats s = st_;
  s.latency_samples = latency_us_.size();
  if (!latency_us_.empty()) {
    std::vector<uint32_t> v = latency_us_;
    std::sort(v.begin(), v.end());
    const auto at = [&](double p) {
      const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
      return static_cast<double>(v[i]);
    };
    s.latency_median_us = at(0.5);
    s.latency_p99_us = at(0.99);
    s.latency_max_us = static_cast<double>(v.back());
  }
  return s;
}

}  // namespace softgrasp::hil
