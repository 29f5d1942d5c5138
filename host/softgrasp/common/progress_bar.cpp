#include "softgrasp/common/progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace softgrasp {
namespace {

constexpr std::int64_t kRedrawInterval_ns = 100'000'000;  // 10 Hz

std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = static_cast<long>(std::lround(s));
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, std::uint64_t total_units, bool enabled)
    : label_(std::move(label)), total_(std::max<std::uint64_t>(total_units, 1)),
      active_(enabled && isatty(STDERR_FILENO) == 1), start_(Clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

std::string ProgressBar::format_line(const std::string& label, double fraction, double elapsed_s, int width_chars) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int w = std::max(width_chars, 1);
  const int filled = static_cast<int>(fraction * w);
  std::string bar(static_cast<size_t>(w), ' ');
  for (int i = 0; i < filled; ++i) bar[static_cast<size_t>(i)] = '=';
  if (filled < w) bar[static_cast<size_t>(filled)] = '>';
  const double eta = fraction > 0 ? elapsed_s * (1.0 - fraction) / fraction : -1.0;
  char pct[16];
  std::snprintf(pct, sizeof pct, "%5.1f %%", 100.0 * fraction);
  return label + " [" + bar + "] " + pct + "  ETA " + (fraction >= 1.0 ? std::string("0s") : format_duration(eta)) +
         "  (" + format_duration(elapsed_s) + ")";
}

void ProgressBar::add(std::uint64_t units) {
  const std::uint64_t d = done_.fetch_add(units, std::memory_order_relaxed) + units;
  (void)d;
  if (!active_) return;
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start_).count();
  std::int64_t last = last_draw_ns_.load(std::memory_order_relaxed);
  if (now - last < kRedrawInterval_ns) return;
  if (!last_draw_ns_.compare_exchange_strong(last, now)) return;  // another thread redraws
  std::unique_lock<std::mutex> lock(draw_mutex_, std::try_to_lock);
  if (lock.owns_lock() && !finished_) draw(false);
}

void ProgressBar::finish() {
  if (!active_) return;
  std::lock_guard<std::mutex> lock(draw_mutex_);
  if (finished_) return;
  done_.store(total_, std::memory_order_relaxed);
  draw(true);
  finished_ = true;
}

void ProgressBar::set_note(const std::string& note) {
  if (!active_) return;
  std::lock_guard<std::mutex> lock(draw_mutex_);
  note_ = note;
}

void ProgressBar::redraw() {
  if (!active_) return;
  std::lock_guard<std::mutex> lock(draw_mutex_);
  if (!finished_) draw(false);
}

void ProgressBar::draw(bool final_line) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double frac = static_cast<double>(std::min(done_.load(std::memory_order_relaxed), total_)) /
                      static_cast<double>(total_);
  const std::string line = format_line(label_, frac, elapsed, 30) + (note_.empty() ? "" : "  " + note_);
  std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), final_line ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace softgrasp
