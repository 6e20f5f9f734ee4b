#pragma once
// Offline use of the tracker: a whole session in time order, optionally smoothed (RTS).
#include <armtrack/estimator/map_smoother.hpp>
#include <armtrack/estimator/tracker.hpp>

#include <vector>

namespace armtrack::est {

struct BatchResult {
  std::vector<ArmEstimate> estimates;  ///< one per IMU sample from the first usable detection on
  std::vector<ArmEstimate> lagged;     ///< options.lagged: the fixed-lag track (fixed_lag.hpp), time order
  FixedLagStats lagged_stats;          ///< its counters
  double lagged_time_offset_s = 0.0;   ///< its final camera-IMU offset, s
  TrackerStats stats;
  double time_offset_s = 0.0;  ///< final camera-IMU offset estimate, s
};

struct SmoothOptions {
  bool map = true;  ///< batch MAP smoother (map_smoother.hpp); false: RTS over the filter history
  MapSmootherOptions map_options;  ///< its settings
};

/// Fuses a session: inputs are merged by time (an IMU sample before a detection of the same time)
/// and fed to a Tracker; with smooth, the filter's history is smoothed (not for kDeterministic).
/// options.lagged (without smooth) also gives the fixed-lag track in BatchResult::lagged.
BatchResult fuse_session(const std::vector<ImuMeasurement>& imu,
                         const std::vector<PixelDetection>& detections, const CameraModel& camera,
                         const Subject& subject, TrackerOptions options, bool smooth,
                         const SmoothOptions& smooth_options = {});

}  // namespace armtrack::est
