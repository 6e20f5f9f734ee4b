#include <armtrack/portal/alerts.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace armtrack::portal {

namespace {
constexpr std::int64_t kSecondNs = 1'000'000'000;
constexpr std::int64_t kDayNs = 86400 * kSecondNs;
constexpr std::int64_t kWeekNs = 7 * kDayNs;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::int64_t last_data_ns(const SessionSummary& s) {
  return std::max({s.t_start_ns, s.t_end_ns, s.t_last_sample_ns});
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

std::int64_t week_start_ns(std::int64_t t_ns) {
  // 1970-01-01 was a Thursday: Monday 1970-01-05 00:00 UTC is 4 days in.
  const std::int64_t monday0 = 4 * kDayNs;
  const std::int64_t since = t_ns - monday0;
  const std::int64_t weeks = since >= 0 ? since / kWeekNs : -((-since + kWeekNs - 1) / kWeekNs);
  return monday0 + weeks * kWeekNs;
}

int sessions_expected_by(int prescribed, std::int64_t now_ns) {
  const double share = static_cast<double>(now_ns - week_start_ns(now_ns)) / static_cast<double>(kWeekNs);
  return static_cast<int>(std::floor(prescribed * share + 1e-9));
}

std::vector<Alert> evaluate_alerts(const Thresholds& t, const std::vector<SessionSummary>& recent,
                                   const SessionSummary* newest, std::int64_t this_week,
                                   std::int64_t now_ns) {
  std::vector<Alert> out;
  if (t.sessions_per_week > 0) {
    const int expected = sessions_expected_by(t.sessions_per_week, now_ns);
    if (this_week < expected)
      out.push_back({"plan", std::to_string(this_week) + " of " + std::to_string(t.sessions_per_week) +
                                 " prescribed sessions this week; " + std::to_string(expected) +
                                 " expected by now"});
  }
  const SessionSummary* last = nullptr;
  for (const auto& s : recent)
    if (s.has_metrics && s.status != "open") {
      last = &s;
      break;
    }
  if (last) {
    std::vector<double> peaks;
    for (const auto& s : recent)
      if (&s != last && s.has_metrics && s.t_start_ns < last->t_start_ns &&
          s.t_start_ns >= last->t_start_ns - 2 * kWeekNs && std::isfinite(s.elbow_max_deg))
        peaks.push_back(s.elbow_max_deg);
    if (!peaks.empty() && std::isfinite(last->elbow_max_deg)) {
      const double m = median(peaks);
      if (last->elbow_max_deg <= m - t.flexion_drop_deg)
        out.push_back(
            {"flexion", "peak elbow flexion " + fmt("%.0f", last->elbow_max_deg) +
                            "\xC2\xB0 in the last session, " + fmt("%.0f", m - last->elbow_max_deg) +
                            "\xC2\xB0 below the two-week median of " + fmt("%.0f", m) + "\xC2\xB0"});
    }
    const double poor = last->fraction_occluded + last->fraction_inertial;
    if (std::isfinite(poor) && poor > t.poor_data_fraction)
      out.push_back({"data", fmt("%.0f", 100.0 * poor) +
                                 " % of the last session was occluded or tracked by the "
                                 "motion sensor alone (limit " +
                                 fmt("%.0f", 100.0 * t.poor_data_fraction) + " %)"});
  }
  std::int64_t last_ns = newest ? last_data_ns(*newest) : 0;
  for (const auto& s : recent) last_ns = std::max(last_ns, last_data_ns(s));
  const double hours = static_cast<double>(now_ns - last_ns) / (3600.0 * kSecondNs);
  if (last_ns == 0)
    out.push_back({"silence", "no data recorded yet"});
  else if (hours >= t.no_data_hours)
    out.push_back({"silence",
                   "no data for " + (hours >= 48 ? fmt("%.0f days", hours / 24) : fmt("%.0f hours", hours))});
  return out;
}

}  // namespace armtrack::portal
