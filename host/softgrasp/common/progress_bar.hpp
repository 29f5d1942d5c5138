#pragma once
// A terminal progress bar for long searches (exhaustive grasp search, proposal section 3.4.1:
// C(n, k) subsets can take minutes). Prints to stderr only when stderr is a terminal
// (isatty(2)) and the caller did not ask for quiet; otherwise every call is a no-op apart from
// counting. Redraws at most every 100 ms (~10 Hz): "label [=====>    ]  42.3 %  ETA 1m23s".
//
// Thread-safe: add() may be called from any number of threads; the work counter is atomic and
// the redraw is guarded by a mutex taken with try_lock, so a thread never waits for another's
// redraw. The ETA is the elapsed time times (total - done) / done (uniform rate assumption).
// One bar per phase of a long command (plan: the discrete search, then "local optimisations
// n/m, best so far"), so no phase runs silent behind a bar that already said 100 %.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace softgrasp {

class ProgressBar {
 public:
  /// total_units: the amount of work that is 100 %. enabled = false (or stderr not a
  /// terminal) keeps the bar silent.
  ProgressBar(std::string label, std::uint64_t total_units, bool enabled);
  ~ProgressBar();  ///< finish() if not yet done
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Adds done work (thread-safe); redraws when the last redraw is >= 100 ms old.
  void add(std::uint64_t units);
  /// Draws 100 % and ends the line (once; idempotent).
  void finish();
  /// Text after the bar ("best 2.589 N"), shown from the next redraw on.
  void set_note(const std::string& note);
  /// Redraws now (a step of coarse work, e.g. one local optimisation of several, is worth a line).
  void redraw();

  bool active() const { return active_; }
  std::uint64_t done_units() const { return done_.load(std::memory_order_relaxed); }

  /// The text of one redraw (exposed for tests): fraction in [0, 1], seconds elapsed.
  static std::string format_line(const std::string& label, double fraction, double elapsed_s, int width_chars);

 private:
  void draw(bool final_line);

  using Clock = std::chrono::steady_clock;
  std::string label_;
  std::string note_;  // guarded by draw_mutex_
  std::uint64_t total_;
  bool active_;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<std::int64_t> last_draw_ns_{0};
  std::mutex draw_mutex_;
  Clock::time_point start_;
  bool finished_ = false;
};

}  // namespace softgrasp
