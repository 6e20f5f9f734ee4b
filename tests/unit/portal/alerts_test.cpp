#include <gtest/gtest.h>
#include <armtrack/portal/alerts.hpp>

namespace armtrack::portal {
namespace {

constexpr std::int64_t kDay = 86400LL * 1'000'000'000LL;
// Wednesday 2025-12-10 12:00 UTC: 2 days and 12 hours into the week.
constexpr std::int64_t kNow = 1765368000LL * 1'000'000'000LL;

SessionSummary session(std::int64_t start, double peak, double occluded = 0.0, double inertial = 0.0) {
  SessionSummary s;
  s.session_id = std::to_string(start);
  s.t_start_ns = start;
  s.t_end_ns = start + 600'000'000'000LL;
  s.t_last_sample_ns = s.t_end_ns;
  s.status = "complete";
  s.has_metrics = true;
  s.elbow_max_deg = peak;
  s.fraction_occluded = occluded;
  s.fraction_inertial = inertial;
  return s;
}

bool has(const std::vector<Alert>& a, const std::string& kind) {
  for (const auto& x : a)
    if (x.kind == kind) return true;
  return false;
}

TEST(Alerts, week_starts_on_monday) {
  EXPECT_EQ(week_start_ns(kNow), kNow - 2 * kDay - kDay / 2);
  EXPECT_EQ(week_start_ns(week_start_ns(kNow)), week_start_ns(kNow));
}

TEST(Alerts, plan_is_pro_rata) {
  EXPECT_EQ(sessions_expected_by(7, kNow), 2);  // 2.5 days of 7
  EXPECT_EQ(sessions_expected_by(5, week_start_ns(kNow)), 0);
  Thresholds t;
  t.sessions_per_week = 7;
  const std::vector<SessionSummary> recent = {session(kNow - kDay, 100)};
  const auto n = &recent.front();
  EXPECT_TRUE(has(evaluate_alerts(t, recent, n, 1, kNow), "plan"));
  EXPECT_FALSE(has(evaluate_alerts(t, recent, n, 2, kNow), "plan"));
  t.sessions_per_week = 0;
  EXPECT_FALSE(has(evaluate_alerts(t, recent, n, 0, kNow), "plan"));
}

TEST(Alerts, peak_flexion_below_the_two_week_median) {
  Thresholds t;
  std::vector<SessionSummary> recent = {session(kNow - 1 * kDay, 95), session(kNow - 2 * kDay, 106),
                                        session(kNow - 3 * kDay, 105), session(kNow - 5 * kDay, 110),
                                        session(kNow - 20 * kDay, 20)};  // older than two weeks: not counted
  EXPECT_TRUE(has(evaluate_alerts(t, recent, &recent[0], 4, kNow), "flexion"));  // median 106: 11 below
  recent[0].elbow_max_deg = 97;                                                  // 9 below
  EXPECT_FALSE(has(evaluate_alerts(t, recent, &recent[0], 4, kNow), "flexion"));
  t.flexion_drop_deg = 8;
  EXPECT_TRUE(has(evaluate_alerts(t, recent, &recent[0], 4, kNow), "flexion"));
}

TEST(Alerts, poor_data_share) {
  Thresholds t;
  std::vector<SessionSummary> recent = {session(kNow - kDay, 100, 0.15, 0.06)};
  EXPECT_TRUE(has(evaluate_alerts(t, recent, &recent[0], 1, kNow), "data"));
  recent[0].fraction_inertial = 0.04;
  EXPECT_FALSE(has(evaluate_alerts(t, recent, &recent[0], 1, kNow), "data"));
}

TEST(Alerts, no_data_for_72_hours) {
  Thresholds t;
  const auto old = session(kNow - 4 * kDay, 100);
  EXPECT_TRUE(has(evaluate_alerts(t, {}, &old, 0, kNow), "silence"));
  const auto fresh = session(kNow - 2 * kDay, 100);
  EXPECT_FALSE(has(evaluate_alerts(t, {fresh}, &fresh, 0, kNow), "silence"));
  EXPECT_TRUE(has(evaluate_alerts(t, {}, nullptr, 0, kNow), "silence"));  // none ever
  t.no_data_hours = 24;
  EXPECT_TRUE(has(evaluate_alerts(t, {fresh}, &fresh, 0, kNow), "silence"));
}

}  // namespace
}  // namespace armtrack::portal
