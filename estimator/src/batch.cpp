// Offline fusion of a session (used by `armtrack fuse` and the benchmark).
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/batch.hpp>
#include <armtrack/estimator/orientation_filter.hpp>
#include <armtrack/estimator/smoother.hpp>

#include <algorithm>

namespace armtrack::est {
namespace {

// Puts the smoothed wrist states back into the per-IMU estimates (elbow and angles follow).
void apply_smoothed(std::vector<FilterNode>& nodes, const std::vector<ImuMeasurement>& imu,
                    const std::vector<int>& estimate_of_imu, const Subject& subject,
                    std::vector<ArmEstimate>& estimates) {
  for (const FilterNode& n : nodes) {
    if (n.imu_index < 0 || n.imu_index >= static_cast<int>(imu.size())) continue;
    const int k = estimate_of_imu[n.imu_index];
    if (k < 0) continue;
    ArmEstimate& e = estimates[k];
    e.p_wrist_W = n.x_post.segment<3>(kIdxP);
    e.v_wrist_W = n.x_post.segment<3>(kIdxV);
    e.cov_wrist_W = n.P_post.block<3, 3>(kIdxP, kIdxP);
    e.p_elbow_W = elbow_estimate(subject, imu[n.imu_index].q_W_B, n.x_post);
    e.angles = joint_angles(subject, e.p_shoulder_W, e.p_elbow_W, e.p_wrist_W);
    e.constraint_residual_m = upper_arm_residual(subject, imu[n.imu_index].q_W_B, n.x_post, nullptr);
  }
}

}  // namespace

BatchResult fuse_session(const std::vector<ImuMeasurement>& imu_in,
                         const std::vector<PixelDetection>& detections, const CameraModel& camera,
                         const Subject& subject, TrackerOptions options, bool smooth,
                         const SmoothOptions& smooth_options) {
  smooth = smooth && options.method != Method::kDeterministic;
  options.lagged =
      options.lagged && !smooth;  // the lagged track is causal up to its lag: not over smoothed input
  // Offline the orientation is smoothed over the whole session (both directions) before the
  // wrist is; causally the tracker filters it sample by sample.
  std::vector<ImuMeasurement> imu_smoothed;
  if (smooth && options.orientation.enabled) {
    imu_smoothed = imu_in;
    smooth_orientations(imu_smoothed, options.orientation);
    options.orientation.enabled = false;  // the tracker takes them as they are now
    options.ekf.orient_tau_s = options.orientation.smoothed_residual_tau_s;
  }
  const std::vector<ImuMeasurement>& imu = imu_smoothed.empty() ? imu_in : imu_smoothed;
  const bool rts = smooth && !smooth_options.map;
  options.record_for_smoother = rts;
  if (rts) options.history_s = 0.0;
  Tracker tracker(camera, subject, options);
  BatchResult result;
  result.estimates.reserve(imu.size());
  std::vector<int> estimate_of_imu(imu.size(), -1);
  std::size_t d = 0;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    if (auto e = tracker.feed_imu(imu[i])) {
      estimate_of_imu[i] = static_cast<int>(result.estimates.size());
      result.estimates.push_back(*e);
    }
    const double t_next = i + 1 < imu.size() ? imu[i + 1].t : 1e300;
    while (d < detections.size() && detections[d].t < t_next) tracker.feed_detection(detections[d++]);
    if (options.lagged) {
      auto lagged = tracker.take_lagged();
      result.lagged.insert(result.lagged.end(), lagged.begin(), lagged.end());
    }
  }
  if (options.lagged) {
    tracker.finish_lagged();
    auto lagged = tracker.take_lagged();
    result.lagged.insert(result.lagged.end(), lagged.begin(), lagged.end());
    if (const FixedLagSmoother* f = tracker.lagged()) {
      result.lagged_stats = f->stats();
      result.lagged_time_offset_s = f->time_offset_s();
    }
  }
  result.stats = tracker.stats();
  result.time_offset_s = tracker.time_offset_s();
  if (smooth && !rts) {
    // The estimates are one per IMU sample from the first usable detection on (contiguous).
    const auto first =
        std::find_if(estimate_of_imu.begin(), estimate_of_imu.end(), [](int k) { return k >= 0; });
    if (first == estimate_of_imu.end()) return result;
    const auto first_imu = static_cast<std::size_t>(std::distance(estimate_of_imu.begin(), first));
    if (first_imu + result.estimates.size() != imu.size()) return result;
    // MAP from the causal track, root repair against the MAP's offset, MAP again (map_smoother.hpp).
    const MapSmootherOptions& mo = smooth_options.map_options;
    const MapSmootherResult first_map = map_smooth(imu, first_imu, detections, camera, subject, options.ekf,
                                                   mo, result.time_offset_s, result.estimates);
    if (!first_map.usable) return result;
    result.time_offset_s = first_map.time_offset_s;
    if (repair_mirror_segments(imu, first_imu, detections, camera, subject, options.ekf, mo,
                               result.time_offset_s, result.estimates) == 0)
      return result;
    const MapSmootherResult map = map_smooth(imu, first_imu, detections, camera, subject, options.ekf, mo,
                                             result.time_offset_s, result.estimates);
    if (map.usable) result.time_offset_s = map.time_offset_s;
    return result;
  }
  if (rts) {
    for (auto& segment : tracker.filter_segments()) {
      rts_smooth(segment, options.ekf);
      apply_smoothed(segment, imu, estimate_of_imu, subject, result.estimates);
    }
  }
  return result;
}

}  // namespace armtrack::est
