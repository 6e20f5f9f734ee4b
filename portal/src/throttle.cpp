#include <armtrack/portal/throttle.hpp>

#include <algorithm>
#include <sstream>

namespace armtrack::portal {

namespace {
constexpr std::int64_t kHourNs = 3600LL * 1'000'000'000LL;

void forget_old(std::vector<std::int64_t>& log, std::int64_t now_ns) {
  log.erase(std::remove_if(log.begin(), log.end(), [&](std::int64_t t) { return t <= now_ns - kHourNs; }),
            log.end());
}
}  // namespace

GateResult throttle_gate(const ThrottleState& s, std::int64_t now_ns, const ThrottleOptions& o) {
  if (now_ns < s.locked_until_ns) return {Gate::kLocked, s.locked_until_ns};
  if (now_ns < s.next_allowed_ns) return {Gate::kWait, s.next_allowed_ns};
  std::vector<std::int64_t> recent;
  for (auto t : s.evaluations)
    if (t > now_ns - kHourNs) recent.push_back(t);
  if (static_cast<int>(recent.size()) >= o.max_evaluations_per_hour) {
    std::sort(recent.begin(), recent.end());
    // Free again when the oldest of the last max evaluations leaves the hour.
    return {Gate::kHourlyLimit,
            recent[recent.size() - static_cast<std::size_t>(o.max_evaluations_per_hour)] + kHourNs};
  }
  return {Gate::kEvaluate, 0};
}

void throttle_record(ThrottleState& s, bool success, std::int64_t now_ns, const ThrottleOptions& o) {
  forget_old(s.evaluations, now_ns);
  s.evaluations.push_back(now_ns);
  if (success) {
    s.failures = 0;
    s.next_allowed_ns = 0;
    return;
  }
  ++s.failures;
  if (s.failures >= o.lock_after) {
    s.locked_until_ns =
        now_ns + std::chrono::duration_cast<std::chrono::nanoseconds>(o.lock_duration).count();
    s.failures = o.free_failures;
    s.next_allowed_ns = 0;
    return;
  }
  if (s.failures >= o.free_failures) {
    const int doublings = std::min(s.failures - o.free_failures, 30);
    const auto delay = std::chrono::duration_cast<std::chrono::nanoseconds>(o.base_delay).count()
                       << doublings;
    s.next_allowed_ns = now_ns + delay;
  }
}

std::string to_text(const ThrottleState& s) {
  std::ostringstream o;
  o << s.failures << ' ' << s.next_allowed_ns << ' ' << s.locked_until_ns;
  for (auto t : s.evaluations) o << ' ' << t;
  return o.str();
}

ThrottleState throttle_from_text(const std::string& text) {
  std::istringstream in(text);
  ThrottleState s;
  if (!(in >> s.failures >> s.next_allowed_ns >> s.locked_until_ns)) return {};
  std::int64_t t;
  while (in >> t) s.evaluations.push_back(t);
  return s;
}

}  // namespace armtrack::portal
