#pragma once
// Input checks at the bus boundary: a sample that is not finite, too old, from the future, out of
// order or from the wrong sensor is rejected and counted, never fed to the estimator.
#include <armtrack/dds/types.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace armtrack::live {

/// Why a sample was refused. kOutOfRange: finite but beyond any real sensor (an accelerometer over
/// 2000 m/s^2, a gyro over 200 rad/s, a pixel over 10^6 from the image): such values overflow the
/// estimator's arithmetic, so they are refused like NaN rather than fused.
enum class Reject { kNone, kNotFinite, kTooOld, kFromFuture, kOutOfOrder, kWrongSensor, kOutOfRange, kCount };

/// "not finite", "too old", ...
const char* reject_name(Reject r);

struct GateOptions {
  double max_age_s = 1.0;     ///< older than this (measurement time vs the session clock) = too old
  double max_future_s = 0.1;  ///< ahead of the session clock by more than this = from the future
};

/// Per-reason counters.
struct RejectCounts {
  std::array<uint64_t, static_cast<size_t>(Reject::kCount)> by_reason{};
  uint64_t total() const;
  void count(Reject r) { ++by_reason[static_cast<size_t>(r)]; }
  /// "too old 3, out of order 1" (reasons with a count only).
  std::string summary() const;
};

/// Notices the wall clock stepping back (NTP, a manual change): `now` behind where the previous
/// call's wall time plus the steady (monotonic) time elapsed since puts it, by more than kMinStepNs.
/// The steady clock makes the step exact, not "less the time between two samples". A forward step
/// needs nothing: the stamps move forward with it.
class ClockStepDetector {
 public:
  static constexpr int64_t kMinStepNs = 500'000'000;
  /// The step back since the previous call, ns (0 when none); `steady_ns` from a monotonic clock.
  int64_t step(int64_t now_ns, int64_t steady_ns) {
    const int64_t expected = last_ns_ + (steady_ns - last_steady_ns_);
    const int64_t back = last_ns_ > 0 && now_ns < expected - kMinStepNs ? expected - now_ns : 0;
    last_ns_ = now_ns;
    last_steady_ns_ = steady_ns;
    if (back > 0) ++steps_, total_ns_ += back;
    return back;
  }
  /// step() with the steady clock of this process.
  int64_t step(int64_t now_ns);
  uint64_t steps() const { return steps_; }
  int64_t total_ns() const { return total_ns_; }  ///< all steps back together
  /// "wall clock stepped back 2.00 s (1 step)", or "" when it never did.
  std::string summary() const;

 private:
  int64_t last_ns_ = 0;
  int64_t last_steady_ns_ = 0;
  uint64_t steps_ = 0;
  int64_t total_ns_ = 0;
};

/// Checks one stream's samples: time must increase strictly, every number be finite, the
/// measurement time lie within [now - max_age, now + max_future].
class InputGate {
 public:
  explicit InputGate(GateOptions options = {}) : options_(options) {}
  /// `expected_sensor` < 0 accepts any sensor id.
  Reject check(const armtrack_msg_ImuSample& s, int64_t now_ns, int64_t expected_sensor);
  Reject check(const armtrack_msg_Detection& d, int64_t now_ns);
  const RejectCounts& counts() const { return counts_; }
  /// Forgets the last accepted time (a new session starts a new stream).
  void reset_order() { last_t_ns_ = INT64_MIN; }
  /// The wall clock stepped back by `step_ns` (an NTP step): samples stamped after it are earlier
  /// than those before, and are still in order. The order check continues from the stepped time.
  void rebase(int64_t step_ns) {
    if (last_t_ns_ != INT64_MIN) last_t_ns_ -= step_ns;
  }

 private:
  Reject check_time(int64_t t_ns, int64_t now_ns);
  Reject finish(Reject r, int64_t t_ns, int64_t now_ns = INT64_MIN);
  GateOptions options_;
  int64_t last_t_ns_ = INT64_MIN;
  RejectCounts counts_;
};

}  // namespace armtrack::live
