// The plant's timing figures (host/softgrasp/plant/timing_stats.hpp) on synthetic timestamps,
// against order statistics and bit counts worked out by hand, and against a sort.
#include "sg_test.hpp"

#include "softgrasp/plant/timing_stats.hpp"

using namespace softgrasp::plant;

static void nearest_rank_percentiles_by_hand(void** /*state*/) {
  DurationHistogram h;
  for (int64_t v : {5, 1, 3, 2, 4}) h.add(v);
  // n = 5: p50 -> rank ceil(2.5) = 3 -> 3; p99 -> rank 5 -> 5; p1 -> rank 1 -> 1.
  assert_int_equal(h.count(), 5);
  assert_int_equal(h.median(), 3);
  assert_int_equal(h.percentile(99), 5);
  assert_int_equal(h.percentile(1), 1);
  assert_int_equal(h.min(), 1);
  assert_int_equal(h.max(), 5);
  SG_ASSERT_NEAR(h.mean(), 3.0, 1e-12);
  DurationHistogram e;
  for (int64_t v : {40, 10, 30, 20}) e.add(v);
  assert_int_equal(e.median(), 20);  // even n: the lower median (rank 2 of 4)
  assert_int_equal(e.percentile(75), 30);
  assert_int_equal(e.percentile(76), 40);
}

static void samples_beyond_the_bins_stay_exact(void** /*state*/) {
  DurationHistogram h;
  const int64_t big = DurationHistogram::kBins + 12345;
  for (int64_t v : {int64_t{1}, int64_t{2}, int64_t{3}, big, big + 7}) h.add(v);
  assert_int_equal(h.percentile(99), big + 7);
  assert_int_equal(h.percentile(80), big);  // rank 4
  assert_int_equal(h.median(), 3);
  assert_int_equal(h.max(), big + 7);
  h.add(-20);  // a clock step backwards counts as 0
  assert_int_equal(h.negatives(), 1);
  assert_int_equal(h.min(), 0);
  h.clear();
  assert_int_equal(h.count(), 0);
  assert_int_equal(h.median(), 0);
}

static void percentiles_match_a_sort(void** /*state*/) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(6.9, 0.8);  // ~1 ms, with a tail past the bins
  DurationHistogram h;
  std::vector<int64_t> v;
  for (int i = 0; i < 20001; ++i) {
    const int64_t x = static_cast<int64_t>(dist(rng) * (i % 1000 == 0 ? 200.0 : 1.0));
    v.push_back(x);
    h.add(x);
  }
  std::sort(v.begin(), v.end());
  for (double p : {1.0, 10.0, 50.0, 90.0, 99.0, 99.9, 100.0}) {
    const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size()) - 1e-9));
    assert_int_equal(h.percentile(p), v[std::max<size_t>(rank, 1) - 1]);
  }
}

static void latency_from_utime_through_command_to_sync_write(void** /*state*/) {
  LatencyTracker t;
  t.on_setpoints(1000, 1500);  // published at 1000 us, arrived at 1500 us
  t.on_sync_write(0, 1800);    // before the COMMAND that commits it: not its servo write
  t.on_command_frame(2000);
  t.on_sync_write(0, 2500);
  t.on_sync_write(2, 2550);
  t.on_sync_write(1, 2600);
  t.on_sync_write(0, 3500);    // already counted for finger 0
  const DurationHistogram& h = t.latency_us();
  assert_int_equal(h.count(), 3);
  assert_int_equal(h.min(), 1500);
  assert_int_equal(h.median(), 1550);
  assert_int_equal(h.max(), 1600);
  // Two messages before one COMMAND share it; a third, after it, waits for the next.
  LatencyTracker u;
  u.on_setpoints(0, 100);
  u.on_setpoints(500, 600);
  u.on_command_frame(700);
  u.on_setpoints(900, 950);
  u.on_sync_write(0, 800);
  assert_int_equal(u.latency_us().count(), 2);
  assert_int_equal(u.latency_us().min(), 300);
  assert_int_equal(u.latency_us().max(), 800);
  u.on_sync_write(0, 1200);  // the third is not committed yet
  assert_int_equal(u.latency_us().count(), 2);
  u.on_command_frame(1300);
  u.on_sync_write(0, 1400);
  assert_int_equal(u.latency_us().count(), 3);
  assert_int_equal(u.latency_us().max(), 800);
  assert_int_equal(u.messages(), 3);
  // The race of a real poll loop: the committing COMMAND (heard at 2000, after the publish at
  // 1900) and the sync writes after it are read from the CAN and servo sockets before the
  // message from the LCM socket (2600). A COMMAND before the publish (1800) commits nothing.
  LatencyTracker r;
  r.on_command_frame(1800);
  r.on_sync_write(0, 1850);
  r.on_command_frame(2000);
  r.on_sync_write(0, 2400);
  r.on_sync_write(1, 2450);
  r.on_sync_write(0, 2500);
  r.on_setpoints(1900, 2600);
  assert_int_equal(r.latency_us().count(), 2);   // fingers 0 and 1 at once: 2400 - 1900, 2450 - 1900
  assert_int_equal(r.latency_us().min(), 500);
  assert_int_equal(r.latency_us().max(), 550);
  r.on_sync_write(2, 2700);                        // finger 2's write comes later
  assert_int_equal(r.latency_us().count(), 3);
  assert_int_equal(r.latency_us().max(), 800);
}

static void loop_period_and_jitter_by_hand(void** /*state*/) {
  LoopPeriodTracker t;
  for (int64_t x : {0, 1000, 2100, 2900}) t.on_sync_write(0, x);
  for (int64_t x : {50, 1050}) t.on_sync_write(1, x);
  // Bus 0: periods 1000, 1100, 800 -> sorted 800, 1000, 1100: median 1000, p99 1100, p1 800.
  const DurationHistogram& b0 = t.period_us(0);
  assert_int_equal(b0.count(), 3);
  assert_int_equal(b0.median(), 1000);
  assert_int_equal(b0.percentile(99) - b0.percentile(1), 300);
  assert_int_equal(b0.max(), 1100);
  assert_int_equal(t.period_us(1).count(), 1);
  assert_int_equal(t.all_us().count(), 4);  // 800, 1000, 1000, 1100
  assert_int_equal(t.all_us().median(), 1000);
  assert_int_equal(t.sync_writes(0), 4);
}

static void bus_load_over_one_second_windows(void** /*state*/) {
  BusLoadMeter m;
  // Window 1 (0..1 s): 1000 frames of 8 bytes: 47 + 64 + floor(97 / 4) = 135 bits each (the
  // hand_protocol.h header's figure) -> 135 000 bit/s = 13.5 % of 1 Mbit/s.
  for (int i = 0; i < 1000; ++i) m.on_frame(1000 + i * 900, 8);
  // Window 2: 500 frames of 0 bytes: 47 + floor(33 / 4) = 55 bits -> 27 500 bit/s = 2.75 %.
  for (int i = 0; i < 500; ++i) m.on_frame(1000 + 1000000 + i * 1000, 0);
  m.advance(1000 + 2000000);
  assert_int_equal(static_cast<int>(m.windows_percent().size()), 2);
  SG_ASSERT_NEAR(m.windows_percent()[0], 13.5, 1e-12);
  SG_ASSERT_NEAR(m.windows_percent()[1], 2.75, 1e-12);
  SG_ASSERT_NEAR(m.mean_percent(), (13.5 + 2.75) / 2, 1e-12);
  SG_ASSERT_NEAR(m.max_percent(), 13.5, 1e-12);
  assert_int_equal(m.frames(), 1500);
  assert_int_equal(static_cast<int64_t>(m.bits()), 1000 * 135 + 500 * 55);
  // A silent second is a window of 0 %.
  m.advance(1000 + 3000000);
  SG_ASSERT_NEAR(m.windows_percent().back(), 0.0, 0.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(nearest_rank_percentiles_by_hand),
      cmocka_unit_test(samples_beyond_the_bins_stay_exact),
      cmocka_unit_test(percentiles_match_a_sort),
      cmocka_unit_test(latency_from_utime_through_command_to_sync_write),
      cmocka_unit_test(loop_period_and_jitter_by_hand),
      cmocka_unit_test(bus_load_over_one_second_windows),
  };
  return cmocka_run_group_tests_name("plant/timing_stats", tests, nullptr, nullptr);
}
