#include <armtrack/live/convert.hpp>
#include <armtrack/live/input_gate.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace armtrack::live {

namespace {
// Beyond any sensor armtrack reads (Xsens MTi: +-160 m/s^2, +-35 rad/s), with a wide margin.
constexpr double kMaxSpecificForce = 2000.0;  // m/s^2
constexpr double kMaxRate = 200.0;            // rad/s
constexpr double kMaxMagnetic = 1e4;          // device units (about 1 for the Earth's field)
constexpr double kMaxPixel = 1e6;             // px from the image origin
}  // namespace

const char* reject_name(Reject r) {
  switch (r) {
    case Reject::kNone:
      return "accepted";
    case Reject::kNotFinite:
      return "not finite";
    case Reject::kTooOld:
      return "too old";
    case Reject::kFromFuture:
      return "from the future";
    case Reject::kOutOfOrder:
      return "out of order";
    case Reject::kWrongSensor:
      return "wrong sensor";
    case Reject::kOutOfRange:
      return "out of range";
    case Reject::kCount:
      break;
  }
  return "?";
}

int64_t ClockStepDetector::step(int64_t now_ns) {
  return step(now_ns, std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count());
}

std::string ClockStepDetector::summary() const {
  if (steps_ == 0) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf, "wall clock stepped back %.2f s (%llu step%s); samples kept in order",
                static_cast<double>(total_ns_) * 1e-9, static_cast<unsigned long long>(steps_),
                steps_ == 1 ? "" : "s");
  return buf;
}

uint64_t RejectCounts::total() const {
  uint64_t n = 0;
  for (auto c : by_reason) n += c;
  return n;
}

std::string RejectCounts::summary() const {
  std::string s;
  for (size_t i = 1; i < by_reason.size(); ++i) {
    if (by_reason[i] == 0) continue;
    if (!s.empty()) s += ", ";
    s += std::string(reject_name(static_cast<Reject>(i))) + " " + std::to_string(by_reason[i]);
  }
  return s;
}

Reject InputGate::check_time(int64_t t_ns, int64_t now_ns) {
  // In doubles: a sample's time may be anything (INT64_MIN from a rogue writer), and the integer
  // difference would overflow. Rounding to ~256 ns at today's epoch does not matter here.
  const double age_ns = static_cast<double>(now_ns) - static_cast<double>(t_ns);
  if (age_ns > options_.max_age_s * 1e9) return Reject::kTooOld;
  if (-age_ns > options_.max_future_s * 1e9) return Reject::kFromFuture;
  if (t_ns <= last_t_ns_) return Reject::kOutOfOrder;
  return Reject::kNone;
}

Reject InputGate::finish(Reject r, int64_t t_ns, int64_t now_ns) {
  // A sample accepted although well ahead of `now` (a wide max_future, a sample stamped just before
  // the wall clock stepped back) does not move the order check: it must not make the samples of
  // the next seconds "out of order".
  if (r == Reject::kNone && !(now_ns != INT64_MIN && static_cast<double>(t_ns) - static_cast<double>(now_ns) >
                                                         static_cast<double>(ClockStepDetector::kMinStepNs)))
    last_t_ns_ = t_ns;
  else
    counts_.count(r);
  return r;
}

Reject InputGate::check(const armtrack_msg_ImuSample& s, int64_t now_ns, int64_t expected_sensor) {
  if (expected_sensor >= 0 && s.sensor_id != static_cast<uint32_t>(expected_sensor))
    return finish(Reject::kWrongSensor, s.t_meas_ns);
  const auto& q = s.q_W_B;
  const bool ok = std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) &&
                  finite(s.f_B) && finite(s.omega_B) && (!s.has_magnetometer || finite(s.m_B));
  if (!ok) return finish(Reject::kNotFinite, s.t_meas_ns);
  const double qn = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (std::abs(qn - 1.0) > 0.01) return finish(Reject::kNotFinite, s.t_meas_ns);
  if (!within(s.f_B, kMaxSpecificForce) || !within(s.omega_B, kMaxRate) ||
      (s.has_magnetometer && !within(s.m_B, kMaxMagnetic)))
    return finish(Reject::kOutOfRange, s.t_meas_ns);
  return finish(check_time(s.t_meas_ns, now_ns), s.t_meas_ns, now_ns);
}

Reject InputGate::check(const armtrack_msg_Detection& d, int64_t now_ns) {
  if (d.state == armtrack_msg_DETECTION_OK && !(std::isfinite(d.u_px) && std::isfinite(d.v_px)))
    return finish(Reject::kNotFinite, d.t_exposure_ns);
  if (d.state == armtrack_msg_DETECTION_OK &&
      !(std::abs(d.u_px) <= kMaxPixel && std::abs(d.v_px) <= kMaxPixel))
    return finish(Reject::kOutOfRange, d.t_exposure_ns);
  return finish(check_time(d.t_exposure_ns, now_ns), d.t_exposure_ns, now_ns);
}

}  // namespace armtrack::live
