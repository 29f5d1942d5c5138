// Tests for comm/lcm_util's pump_lcm over the in-process memq:// provider (no network): every
// message already queued is delivered, and the call returns after the time it was given, not
// before and not much after.
#include "sg_test.hpp"

#include <lcm/lcm-cpp.hpp>

#include <string>

#include "softgrasp/comm/lcm_util.hpp"

using namespace softgrasp;

namespace {
struct Counter {
  int n = 0;
  void on(const lcm::ReceiveBuffer*, const std::string&) { ++n; }
};
}  // namespace

static void pump_delivers_what_is_queued_and_returns_on_time(void**) {
  lcm::LCM l("memq://");
  assert_true(l.good());
  Counter c;
  l.subscribe("PUMP_TEST", &Counter::on, &c);
  const char payload[4] = {1, 2, 3, 4};
  for (int i = 0; i < 3; ++i) assert_int_equal(l.publish("PUMP_TEST", payload, sizeof payload), 0);
  const int64_t t0 = comm::monotonic_us();
  comm::pump_lcm(l, 60, 5);
  const int64_t dt_us = comm::monotonic_us() - t0;
  assert_int_equal(c.n, 3);
  SG_ASSERT_TRUE_MSG(dt_us >= 60000, "returned after %lld us, asked for 60 ms", static_cast<long long>(dt_us));
  // Not a speed assertion: 5 s only catches a pump that waits for messages that never come.
  SG_ASSERT_TRUE_MSG(dt_us < 5000000, "returned after %lld us, asked for 60 ms", static_cast<long long>(dt_us));
  // Nothing queued: it still returns.
  comm::pump_lcm(l, 0, 1);
  assert_int_equal(c.n, 3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(pump_delivers_what_is_queued_and_returns_on_time),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
