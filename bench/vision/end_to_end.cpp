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
#include <vector>

namespace armtrack::bench {

namespace {

// Runs one of the armtrack executables next to this one; "" or why it failed.
std::string run_tool(const std::filesystem::path& dir, const std::string& name, std::vector<std::string> args,
                     const std::string& log) {
  args.insert(args.begin(), live::self_dir() + "/armtrack-" + name);
  live::Child child(name, args, (dir / log).string());
  const int rc = child.wait(std::chrono::minutes(10));
  if (rc == 0) return {};
  return "armtrack-" + name + " exited with " + std::to_string(rc) + " (log " + (dir / log).string() + ")";
}

}  // namespace

EndToEnd measure_end_to_end(const std::filesystem::path& dir, const std::string& pattern, double duration_s,
                            const std::string& scene) {
  EndToEnd r;
  const std::string name = "e2e-" + pattern + (scene == "default" ? "" : "-" + scene);
  const std::filesystem::path session = dir / name;
  try {
    std::vector<std::string> sim = {"--pattern", pattern, "--duration", std::to_string(duration_s),
                                    "--seed",    "1",     "-o",         session.string()};
    if (scene == "default") sim.insert(sim.end() - 2, "--video");
    r.error = run_tool(dir, "sim", sim, name + ".log");
    if (r.error.empty() && scene != "default")
      r.error = run_tool(dir, "render", {session.string(), "--scene", scene}, name + "-render.log");
    if (!r.error.empty()) return r;
    const io::SessionFolder s = io::read_session_folder(session);
    vision::OfflineOptions o;
    o.samples = vision::read_colour_samples_csv(session / "colour_samples.csv");
    const auto model = vision::model_from_video(session / "video.avi", o.samples);
    const auto track =
        vision::track_video(session / "video.avi", vision::read_frames_csv(session / "frames.csv"), model, o);
    r.frames = track.frames.size();
    for (const auto& f : track.frames) r.detections += f.found ? 1 : 0;
    io::EvalOptions eo;
    eo.skip_first_s = 1.0;  // the filter's initialisation window, as the estimator benchmark skips it
    const auto fuse = [&](const std::vector<est::PixelDetection>& detections, bool smooth) {
      const auto result = est::fuse_session(s.imu, detections, s.camera, s.subject, {}, smooth);
      return io::evaluate(result.estimates, s.truth, eo);
    };
    const auto from_pixels = fuse(track.detections, false);
    const auto simulated = fuse(s.detections, false);
    r.wrist_rmse_pixels_smoothed_cm = fuse(track.detections, true).wrist.rmse_cm;
    r.wrist_rmse_simulated_smoothed_cm = fuse(s.detections, true).wrist.rmse_cm;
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
