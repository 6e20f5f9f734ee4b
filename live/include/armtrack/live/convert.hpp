#pragma once
// Conversions between the DDS types (armtrack_msg_*, ns since the Unix epoch) and the estimator's
// structs (est::*, double seconds). Estimator time is seconds since a session's time base (its
// start), so that doubles keep sub-microsecond resolution and a restarted node uses the same base.
#include <armtrack/dds/types.hpp>
#include <armtrack/estimator/types.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace armtrack::live {

/// Estimator seconds <-> bus nanoseconds: t = (t_ns - t0_ns) * 1e-9.
struct TimeBase {
  int64_t t0_ns = 0;  ///< origin, ns since the Unix epoch (the session's start)
  double seconds(int64_t t_ns) const { return static_cast<double>(t_ns - t0_ns) * 1e-9; }
  int64_t ns(double t_s) const;
};

/// Every component finite.
inline bool finite(const armtrack_msg_Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
/// Every component within +-limit (false for NaN).
inline bool within(const armtrack_msg_Vec3& v, double limit) {
  return std::abs(v.x) <= limit && std::abs(v.y) <= limit && std::abs(v.z) <= limit;
}

/// Copies `text` into a bounded IDL string (truncating, always NUL-terminated).
template <size_t N>
void set_text(char (&dst)[N], std::string_view text) {
  const size_t n = text.size() < N - 1 ? text.size() : N - 1;
  std::memcpy(dst, text.data(), n);
  dst[n] = '\0';
}

est::ImuMeasurement to_est(const armtrack_msg_ImuSample& s, const TimeBase& base);
/// A detection in state OK carries a pixel; OCCLUDED and LOST become "no detection".
est::PixelDetection to_est(const armtrack_msg_Detection& d, const TimeBase& base);
est::Subject to_est(const armtrack_msg_SubjectModel& s);
est::CameraModel to_est(const armtrack_msg_CameraCalibration& c);

armtrack_msg_SubjectModel to_msg(const est::Subject& s);
armtrack_msg_CameraCalibration to_msg(const est::CameraModel& c, uint32_t camera_id);

/// The ArmState of one estimate of a track (lag_s: data used beyond its time, 0 for the causal
/// track). Keys, sequence and times are the caller's (see PatientFusion).
armtrack_msg_ArmState to_msg(const est::ArmEstimate& e,
                             armtrack_msg_ArmTrack track = armtrack_msg_TRACK_CAUSAL, double lag_s = 0.0);

/// An ArmState back as an estimate (for evaluation against truth): mode from method and flags.
est::ArmEstimate to_est(const armtrack_msg_ArmState& s, const TimeBase& base);

/// "fused", "occluded", "inertial", "deterministic" from an ArmState's method and flags; "uncertain"
/// while its two roots are undecided (ARM_AMBIGUOUS): the pose shown may be the wrong one of two.
const char* mode_text(const armtrack_msg_ArmState& s);

/// ARM_* flag bits of an estimate's mode and gate results.
uint32_t arm_flags(const est::ArmEstimate& e);

}  // namespace armtrack::live
