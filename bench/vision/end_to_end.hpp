#pragma once
// End to end from pixels (issue 4's last target): a `sim --video` session, its video tracked by
// the wrist-band tracker, fused by the estimator (ekf-lm, causal), against the same session fused
// from the simulator's own detections (4 px noise).
#include <filesystem>
#include <string>

namespace armtrack::bench {

struct EndToEnd {
  double wrist_rmse_pixels_cm = 0, wrist_rmse_simulated_cm = 0;  ///< ekf-lm, after the first second
  double elbow_rmse_pixels_cm = 0, elbow_rmse_simulated_cm = 0;
  /// The same through the offline smoother, which does not flip between the arm's two roots as the
  /// causal filter can: what the detections themselves are worth.
  double wrist_rmse_pixels_smoothed_cm = 0, wrist_rmse_simulated_smoothed_cm = 0;
  std::size_t frames = 0, detections = 0;  ///< tracked frames, frames with the band found
  std::string error;                       ///< why it could not be measured (empty when it was)
};

/// Runs armtrack-sim (next to this executable) --pattern PATTERN --duration S --seed 1 into
/// dir/e2e-PATTERN[-SCENE] and armtrack-render --scene SCENE on it (sim --video for the default),
/// then tracks from the colour samples and fuses in this process.
EndToEnd measure_end_to_end(const std::filesystem::path& dir, const std::string& pattern, double duration_s,
                            const std::string& scene = "default");

}  // namespace armtrack::bench
