#pragma once
// SessionInfo: ids, building the sample a session opener publishes, reading the parts nodes need.
#include <armtrack/dds/types.hpp>
#include <armtrack/estimator/types.hpp>

#include <cstdint>
#include <string>

namespace armtrack::live {

/// A new session id, unique and sortable by start time: "YYYYMMDDTHHMMSS.mmmZ-xxxx" (UTC, ISO 8601
/// basic format with milliseconds; xxxx 4 random hex digits so that two openers in the same
/// millisecond still differ).
std::string make_session_id(int64_t t_start_ns);
/// True when `id` has the make_session_id() shape.
bool valid_session_id(const std::string& id);

/// What a session opener (armtrack session start, armtrack demo) says about the session.
struct SessionSpec {
  std::string patient_id;      ///< pseudonymous code [A-Za-z0-9_-]{1,64}
  est::Subject subject;        ///< arm model
  est::CameraModel camera;     ///< intrinsics and world pose of the camera
  uint32_t camera_id = 0;      ///< Detection.camera_id of the camera
  uint32_t imu_sensor_id = 0;  ///< ImuSample.sensor_id of the arm's IMU
  std::string pattern;         ///< exercise pattern when known ("circle", ...), else ""
};

/// An OPEN SessionInfo. Throws std::invalid_argument for an invalid patient code.
armtrack_msg_SessionInfo make_session_info(const SessionSpec& spec, const std::string& session_id,
                                           int64_t t_start_ns);
/// The same sample, closed at t_end_ns.
armtrack_msg_SessionInfo closed(const armtrack_msg_SessionInfo& open, int64_t t_end_ns);

/// Time on the session's clock: the wall clock, or for a playback session the recorded time the
/// player is at (recorded = wall + offset). Checks of age and latency use this.
/// Saturates instead of overflowing when the offset is garbage (session_problem() refuses those).
inline int64_t session_clock_ns(const armtrack_msg_SessionInfo& s, int64_t wall_ns) {
  if (!s.playback) return wall_ns;
  int64_t t = 0;
  if (__builtin_add_overflow(wall_ns, s.playback_clock_offset_ns, &t))
    return s.playback_clock_offset_ns > 0 ? INT64_MAX : INT64_MIN;
  return t;
}

/// What makes a received SessionInfo unusable, in plain words ("forearm length nan m is not in
/// (0, 2) m"), or "" when it can be used: a start time, subject and camera the estimator can work
/// with. Any participant may publish into a partition: nothing is trusted before this check.
std::string session_problem(const armtrack_msg_SessionInfo& s);

/// "UTC ISO 8601" text of a time, for people: 2026-12-12 22:30:00.123Z.
std::string format_utc(int64_t t_ns);

}  // namespace armtrack::live
