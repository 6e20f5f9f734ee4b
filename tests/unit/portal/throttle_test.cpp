#include <gtest/gtest.h>
#include <armtrack/portal/throttle.hpp>

namespace armtrack::portal {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

TEST(Throttle, five_failures_cost_nothing_then_the_delay_doubles) {
  ThrottleState s;
  std::int64_t t = 1000 * kS;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate);
    throttle_record(s, false, t);
  }
  ASSERT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate);
  throttle_record(s, false, t);  // the 5th failure
  EXPECT_EQ(throttle_gate(s, t).gate, Gate::kWait);
  EXPECT_EQ(throttle_gate(s, t).retry_after_ns, t + 1 * kS);
  t += 1 * kS;
  ASSERT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate);
  throttle_record(s, false, t);  // 6th: 2 s
  EXPECT_EQ(throttle_gate(s, t + kS).gate, Gate::kWait);
  EXPECT_EQ(throttle_gate(s, t).retry_after_ns, t + 2 * kS);
  t += 2 * kS;
  throttle_record(s, false, t);  // 7th: 4 s
  EXPECT_EQ(throttle_gate(s, t).retry_after_ns, t + 4 * kS);
}

TEST(Throttle, locks_after_ten_failures_then_delays_again) {
  ThrottleState s;
  std::int64_t t = 1000 * kS;
  for (int i = 0; i < 10; ++i) {
    const auto g = throttle_gate(s, t);
    if (g.gate == Gate::kWait) t = g.retry_after_ns;
    ASSERT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate) << i;
    throttle_record(s, false, t);
  }
  const auto g = throttle_gate(s, t);
  EXPECT_EQ(g.gate, Gate::kLocked);
  EXPECT_EQ(g.retry_after_ns, t + 15 * 60 * kS);
  EXPECT_EQ(throttle_gate(s, t + 15 * 60 * kS - 1).gate, Gate::kLocked);
  t += 15 * 60 * kS;
  ASSERT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate);
  throttle_record(s, false, t);  // after the lock, each failure delays again
  EXPECT_EQ(throttle_gate(s, t).gate, Gate::kWait);
}

TEST(Throttle, a_success_resets_the_failures) {
  ThrottleState s;
  std::int64_t t = 1000 * kS;
  for (int i = 0; i < 4; ++i) throttle_record(s, false, t);
  throttle_record(s, true, t);
  for (int i = 0; i < 4; ++i) throttle_record(s, false, t);
  EXPECT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate);
}

TEST(Throttle, evaluates_at_most_a_hundred_an_hour) {
  ThrottleState s;
  const std::int64_t t0 = 100000 * kS;
  for (int i = 0; i < 100; ++i) {
    const std::int64_t t = t0 + i * 30 * kS;
    ASSERT_EQ(throttle_gate(s, t).gate, Gate::kEvaluate) << i;
    throttle_record(s, true, t);  // even successes count
  }
  const std::int64_t t = t0 + 100 * 30 * kS;
  const auto g = throttle_gate(s, t);
  EXPECT_EQ(g.gate, Gate::kHourlyLimit);
  EXPECT_EQ(g.retry_after_ns, t0 + 3600 * kS);  // when the first of them leaves the hour
  EXPECT_EQ(throttle_gate(s, t0 + 3600 * kS + 1).gate, Gate::kEvaluate);
}

TEST(Throttle, survives_its_text_form) {
  ThrottleState s;
  for (int i = 0; i < 6; ++i) throttle_record(s, false, (100 + i) * kS);
  const auto back = throttle_from_text(to_text(s));
  EXPECT_EQ(back.failures, s.failures);
  EXPECT_EQ(back.next_allowed_ns, s.next_allowed_ns);
  EXPECT_EQ(back.evaluations, s.evaluations);
  EXPECT_EQ(throttle_from_text("garbage").failures, 0);
}

}  // namespace
}  // namespace armtrack::portal
