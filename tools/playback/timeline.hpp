#pragma once
// A recorded session as one time-ordered list of samples to republish: each at its recorded
// receipt time (so that a detection arrives after newer IMU samples, as it did live), carrying its
// original measurement time.
#include <armtrack/dds/types.hpp>
#include <armtrack/store/export.hpp>

#include <cstdint>
#include <variant>
#include <vector>

namespace armtrack::playback {

using Message = std::variant<armtrack_msg_ImuSample, armtrack_msg_Detection, armtrack_msg_ArmState>;

struct Event {
  std::int64_t t_schedule_ns;  ///< recorded receipt time (measurement time when none)
  Message msg;
};

struct TimelineOptions {
  bool imu = true;          ///< republish ImuSample
  bool detections = true;   ///< republish Detection
  bool arm_states = false;  ///< republish the recorded ArmState (off: a fusion node recomputes them)
  /// The chosen track is the fixed-lag one ("lagged"): its states say TRACK_LAGGED and this lag, s.
  double lag_s = -1.0;
  std::int64_t from_ns = INT64_MIN;  ///< window, ns since epoch (measurement time)
  std::int64_t to_ns = INT64_MAX;
};

std::vector<Event> make_timeline(const store::SessionData& data, const TimelineOptions& options);

/// Shifts every measurement time of a message by dt (for --loop: times keep increasing).
void shift(Message& m, std::int64_t dt_ns);

}  // namespace armtrack::playback
