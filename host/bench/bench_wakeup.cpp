// bench_wakeup [SECONDS] [--no-realtime]: how late this machine wakes a 1 kHz sleeper - the
// floor under the HIL's loop jitter and the reason the POSIX firmware port widens the bounds a
// stall trips (firmware/ports/posix/main_posix.c). A SCHED_FIFO 20 thread (as the HIL chain
// runs; without root or with --no-realtime, SCHED_OTHER) sleeps to absolute 1 ms deadlines
// (clock_nanosleep TIMER_ABSTIME, CLOCK_MONOTONIC, as the firmware's POSIX main loop) for
// SECONDS (default 10) and prints the lateness median, p99, p99.9 and max, and how many
// wake-ups were later than 5, 20 and 100 ms. No verdict: on a shared virtual machine the
// hypervisor can stop a vCPU for tens of ms (54 ms once in 40 s was seen here).
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

double ms_between(const timespec& a, const timespec& b) {
  return static_cast<double>(b.tv_sec - a.tv_sec) * 1e3 + static_cast<double>(b.tv_nsec - a.tv_nsec) / 1e6;
}

double nearest_rank(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const size_t k = static_cast<size_t>(std::max(1.0, std::ceil(p / 100.0 * static_cast<double>(sorted.size()))));
  return sorted[std::min(k, sorted.size()) - 1];
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10.0;
  bool realtime = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-realtime") {
      realtime = false;
    } else {
      char* end = nullptr;
      seconds = std::strtod(argv[i], &end);
      if (end == argv[i] || *end || !(seconds >= 0.1 && seconds <= 3600)) {
        std::fprintf(stderr, "bench_wakeup: '%s' is not a duration in seconds (0.1 .. 3600)\nusage: bench_wakeup [SECONDS] [--no-realtime]\n", argv[i]);
        return 2;
      }
    }
  }
  const char* policy = "SCHED_OTHER";
  if (realtime) {
    sched_param sp{};
    sp.sched_priority = 20;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) policy = "SCHED_FIFO 20";
    else std::fprintf(stderr, "bench_wakeup: no real-time priority (%s); measuring SCHED_OTHER\n", std::strerror(errno));
  }
  const long n = static_cast<long>(seconds * 1000.0);
  std::vector<double> late_ms;
  late_ms.reserve(static_cast<size_t>(n));
  timespec next{}, now{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long k = 0; k < n; ++k) {
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    clock_gettime(CLOCK_MONOTONIC, &now);
    late_ms.push_back(std::max(0.0, ms_between(next, now)));
  }
  if (realtime) {
    sched_param sp{};
    sched_setscheduler(0, SCHED_OTHER, &sp);
  }
  const long over5 = std::count_if(late_ms.begin(), late_ms.end(), [](double v) { return v > 5; });
  const long over20 = std::count_if(late_ms.begin(), late_ms.end(), [](double v) { return v > 20; });
  const long over100 = std::count_if(late_ms.begin(), late_ms.end(), [](double v) { return v > 100; });
  std::sort(late_ms.begin(), late_ms.end());
  std::printf("bench_wakeup (%s, 1 kHz absolute deadlines, %.0f s, %ld wake-ups): lateness median %.3f ms, p99 %.3f ms, "
              "p99.9 %.3f ms, max %.1f ms; later than 5 ms: %ld, 20 ms: %ld, 100 ms: %ld\n",
              policy, seconds, n, nearest_rank(late_ms, 50), nearest_rank(late_ms, 99), nearest_rank(late_ms, 99.9),
              late_ms.empty() ? 0.0 : late_ms.back(), over5, over20, over100);
  return 0;
}
