#include "accuracy.hpp"

#include <armtrack/vision/camera_cv.hpp>
#include <armtrack/vision/synthetic.hpp>

#include <algorithm>
#include <cmath>

namespace armtrack::bench {

RenderedVideo render_video(const std::filesystem::path& dir, const std::string& motion, int frames,
                           std::uint64_t seed, vision::SceneKind scene) {
  const auto camera = vision::reference_webcam();
  const auto subject = vision::reference_subject();
  const cv::Size image(camera.image_width, camera.image_height);
  vision::SceneOptions options;
  options.seed = seed;
  RenderedVideo v;
  v.video =
      dir /
      (motion + (scene == vision::SceneKind::kDefault ? "" : std::string("-") + vision::scene_name(scene)) +
       ".avi");
  std::vector<cv::Point2d> path;
  std::vector<vision::ScenePose> poses;  // one a second, where the body is
  for (int k = 0; k < frames; ++k) {
    const auto pose = vision::arm_pose(subject, motion, k / 25.0);
    const auto& w = pose.p_wrist_W;
    path.push_back(vision::project_world(camera, {cv::Point3d(w.x(), w.y(), w.z())})[0]);
    if (k % 25 == 0) poses.push_back(pose);
  }
  const auto plan =
      vision::plan_scene(scene, path, image, vision::nominal_band_area_px(camera, options, poses.front()),
                         25.0, vision::SceneRenderer(camera, subject, options).body_mask(poses));
  options.distractor = plan.distractor;
  vision::SceneRenderer renderer(camera, subject, options);
  renderer.set_distractor_px(vision::place_distractor(path, image, 45.0));
  renderer.set_lookalikes(plan.lookalikes);
  auto writer = vision::open_mjpeg_writer(v.video, 25.0, image);
  const int gap1 = frames / 3, gap2 = 2 * frames / 3, gap_len = 15;
  int visible = 0;
  for (int k = 0; k < frames; ++k) {
    const double t = k / 25.0;
    const bool occ = scene == vision::SceneKind::kLookalikeHidden
                         ? plan.hidden(k)
                         : (k >= gap1 && k < gap1 + gap_len) || (k >= gap2 && k < gap2 + gap_len);
    const auto pose = vision::arm_pose(subject, motion, t);
    const auto f = renderer.render(pose, k / double(frames - 1), occ, k);
    writer.write(f.bgr);
    v.times.push_back({k, t});
    v.wrist_px.push_back(f.wrist_px);
    v.occluded.push_back(occ);
    v.lookalikes.push_back(f.lookalike_boxes_px);
    v.wrist_W.push_back(pose.p_wrist_W);
    if (!occ && f.band_pixels > 40 && v.samples.size() < 5 && visible++ % 3 == 0) {
      v.samples.push_back({k, f.band_inner_px});
    }
  }
  return v;
}

Score score(const RenderedVideo& v, const vision::OfflineTrack& track) {
  Score s;
  int since_gap = -1;  // frames since the last gap ended, -1 = reacquired or no gap yet
  for (std::size_t k = 0; k < track.frames.size(); ++k) {
    const auto& d = track.frames[k];
    if (d.found && k < v.lookalikes.size()) {
      const cv::Point c(cvRound(d.centroid_px.x), cvRound(d.centroid_px.y));
      for (const auto& box : v.lookalikes[k])
        if ((box + cv::Size(6, 6) - cv::Point(3, 3)).contains(c)) {
          ++s.on_lookalike;
          break;
        }
    }
    if (v.occluded[k]) {
      ++s.occluded;
      s.occluded_none += d.found ? 0 : 1;
      since_gap = 0;
      continue;
    }
    ++s.visible;
    if (since_gap >= 0) {
      if (d.found) {
        s.worst_reacquire_frames = std::max(s.worst_reacquire_frames, since_gap);
        since_gap = -1;
      } else {
        ++since_gap;
      }
    }
    if (!d.found) {
      ++s.visible_lost;
      continue;
    }
    s.errors_px.push_back(cv::norm(d.centroid_px - v.wrist_px[k]));
    s.error_vec_px.push_back(d.centroid_px - v.wrist_px[k]);
  }
  if (since_gap >= 0) s.worst_reacquire_frames = std::max(s.worst_reacquire_frames, since_gap);
  return s;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void bias_and_spread(const std::vector<cv::Point2d>& e, cv::Point2d& mean, cv::Point2d& sd) {
  mean = sd = cv::Point2d(0, 0);
  if (e.empty()) return;
  for (const auto& d : e) mean += d;
  mean *= 1.0 / static_cast<double>(e.size());
  for (const auto& d : e) sd += cv::Point2d((d.x - mean.x) * (d.x - mean.x), (d.y - mean.y) * (d.y - mean.y));
  sd = cv::Point2d(std::sqrt(sd.x / static_cast<double>(e.size())),
                   std::sqrt(sd.y / static_cast<double>(e.size())));
}

}  // namespace armtrack::bench
