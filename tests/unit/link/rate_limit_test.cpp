// The per-patient rate limit of the hospital (link/rate_limit.hpp).
#include <gtest/gtest.h>
#include <armtrack/link/rate_limit.hpp>

namespace armtrack::link {
namespace {

TEST(LinkRateLimit, lets_the_rate_and_its_burst_through_and_refuses_the_rest) {
  RateLimit r(100.0, 200.0);  // 100 per second, 200 at once
  const std::int64_t t0 = 1'000'000'000;
  int passed = 0;
  for (int i = 0; i < 300; ++i) passed += r.take(1.0, t0);
  EXPECT_EQ(passed, 200);  // the burst, then nothing
  EXPECT_EQ(r.refused(), 100u);
  passed = 0;
  for (int ms = 1; ms <= 10'000; ++ms) passed += r.take(1.0, t0 + ms * 1'000'000LL);  // 1 kHz for 10 s
  EXPECT_NEAR(passed, 1000, 2);                                                       // 100 per second
  EXPECT_FALSE(r.take(500.0, t0 + 20'000'000'000LL));  // more than the burst never fits
  EXPECT_TRUE(RateLimit(0.0, 0.0).take(1e9, t0));      // 0: no limit
}

}  // namespace
}  // namespace armtrack::link
