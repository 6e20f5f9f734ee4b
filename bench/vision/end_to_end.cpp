// See end_to_end.hpp.
#include "end_to_end.hpp"

#include <armtrack/estimator/batch.hpp>
#include <armtrack/io/evaluation.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/live/process.hpp>
#include <armtrack/vision/frames_csv.hpp>
#include <armtrack/vision/offline.hpp>

#include <chrono>
#include <exception>

namespace armtrack::bench {

EndToEnd measure_end_to_end(const std::filesystem::path& dir, const std::string& pattern, double duration_s) {
  EndToEnd r;
  const std::filesystem::path session = dir / ("e2e-" + pattern);
  try {
    live::Child sim("sim",
                    {live::self_dir() + "/armtrack-sim", "--pattern", pattern, "--duration",
                     std::to_string(duration_s), "--seed", "1", "--video", "-o", session.string()},
                    (dir / ("e2e-" + pattern + ".log")).string());
    const int rc = sim.wait(std::chrono::minutes(10));
    if (rc != 0) {
      r.error = "armtrack-sim --video exited with " + std::to_string(rc) + " (log in " + dir.string() + ")";
      return r;
    }
    const io::SessionFolder s = io::read_session_folder(session);
    const auto model = vision::model_from_video(
        session / "video.avi", vision::read_colour_samples_csv(session / "colour_samples.csv"));
    const auto track =
        vision::track_video(session / "video.avi", vision::read_frames_csv(session / "frames.csv"), model);
    r.frames = track.frames.size();
    for (const auto& f : track.frames) r.detections += f.found ? 1 : 0;
    io::EvalOptions eo;
    eo.skip_first_s = 1.0;  // the filter's initialisation window, as the estimator benchmark skips it
    const auto fuse = [&](const std::vector<est::PixelDetection>& detections) {
      const auto result = est::fuse_session(s.imu, detections, s.camera, s.subject, {}, false);
      return io::evaluate(result.estimates, s.truth, eo);
    };
    const auto from_pixels = fuse(track.detections);
    const auto simulated = fuse(s.detections);
    r.wrist_rmse_pixels_cm = from_pixels.wrist.rmse_cm;
    r.elbow_rmse_pixels_cm = from_pixels.elbow.rmse_cm;
    r.wrist_rmse_simulated_cm = simulated.wrist.rmse_cm;
    r.elbow_rmse_simulated_cm = simulated.elbow.rmse_cm;
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

}  // namespace armtrack::bench
