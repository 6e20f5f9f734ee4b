// armtrack-bench-vision: the vision targets of issues 4 and 17, printed beside the figures, exit 1 on
// a miss. --help for the options (--frames N for a quicker run, --parts 15 for some parts only).
//  1. centroid error vs the projected wrist on rendered videos (lighting drift, occlusions, MJPG):
//     median <= 1.5 px, p95 <= 4 px; >= 95 % "no detection" while occluded; reacquired within 3
//     frames; and the paper's fixed model without normalisation on the same videos, for comparison.
//     1b. the same per scene with an object of the band's exact colour in view (a cushion 3x its area,
//     a glove crossing near it, the band hidden 1 s beside the cushion), tracked from the colour
//     samples: and no frame reporting the look-alike; the false-lock rate pooled over them.
//     1c. the vision node's start rule without samples, with and without the fusion's gate.
//  2. speed at 640x480 on one core: the tracker beside a bare calcBackProject + CamShift loop (>= 2x).
//  3. calibration on OpenCV's chessboards (opencv-doc left*.jpg, 9x6, 25 mm): RMS < 0.5 px and
//     intrinsics within 1 % of OpenCV's reference (left_intrinsics.yml, and calibrateCamera run here).
//  4. the vision node's per-frame latency on one rendered video at 25 frames/s: grab to publish
//     (the node's own figure, no target) and exposure time to Detection receipt in another process.
//  5. end to end from pixels: sim --video -> track -> fuse within 0.3 cm of fuse on the simulator's
//     own detections of the same session (circle, rectangle, reach, and circle with the static
//     look-alike; --e2e-duration S, default 20).
#include "accuracy.hpp"
#include "end_to_end.hpp"
#include "lookalike_parts.hpp"
#include "node_latency.hpp"

#include <armtrack/live/options.hpp>
#include <armtrack/vision/calibration.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

namespace fs = std::filesystem;
using namespace armtrack;

namespace {

bool g_ok = true;

void check(const char* what, double value, double target, bool at_most, const char* unit) {
  const bool ok = at_most ? value <= target : value >= target;
  g_ok = g_ok && ok;
  std::printf("  %-48s %9.3f %-5s target %s %.3f  %s\n", what, value, unit, at_most ? "<=" : ">=", target,
              ok ? "ok" : "MISSED");
}

struct Accuracy {
  bench::Score pooled;
};

struct Scene {
  const char* motion;
  vision::SceneKind kind;
  std::uint64_t seed;
};
// The existing scenes (issue 4) and the look-alikes of issue 17.
constexpr Scene kScenes[] = {{"circle", vision::SceneKind::kDefault, 11},
                             {"reach", vision::SceneKind::kDefault, 12},
                             {"fast", vision::SceneKind::kDefault, 13}};
constexpr Scene kLookalikeScenes[] = {{"circle", vision::SceneKind::kLookalikeStatic, 14},
                                      {"reach", vision::SceneKind::kLookalikeMoving, 15},
                                      {"circle", vision::SceneKind::kLookalikeHidden, 16}};

std::string label(const Scene& sc) {
  return sc.kind == vision::SceneKind::kDefault
             ? sc.motion
             : std::string(vision::scene_name(sc.kind)) + " (" + sc.motion + ")";
}

bench::Score track_scene(const bench::RenderedVideo& v, const vision::TrackerOptions& options, bool print,
                         const std::string& name) {
  const auto model = vision::model_from_video(v.video, v.samples);
  vision::OfflineOptions o;
  o.tracker = options;
  o.samples = v.samples;
  const auto track = vision::track_video(v.video, v.times, model, o);
  const auto s = bench::score(v, track);
  if (print) {
    std::printf(
        "  %-25s median %.2f px  p95 %.2f px  lost while visible %d/%d  occluded: none %d/%d  reacquired "
        "after <= %d frames  on a look-alike %d\n",
        name.c_str(), bench::quantile(s.errors_px, 0.5), bench::quantile(s.errors_px, 0.95), s.visible_lost,
        s.visible, s.occluded_none, s.occluded, s.worst_reacquire_frames, s.on_lookalike);
    // A bias (constant offset: the wrong physical point) and noise (segmentation jitter) call for
    // different fixes: print both.
    cv::Point2d mean, sd;
    bench::bias_and_spread(s.error_vec_px, mean, sd);
    std::printf("  %-25s error mean (%+.2f, %+.2f) px, sd (%.2f, %.2f) px\n", "", mean.x, mean.y, sd.x, sd.y);
  }
  return s;
}

template <std::size_t N>
Accuracy accuracy(const fs::path& dir, const Scene (&scenes)[N], const vision::TrackerOptions& options,
                  bool print, std::vector<bench::RenderedVideo>* reuse, int frames) {
  Accuracy acc;
  for (std::size_t m = 0; m < N; ++m) {
    if (reuse->size() <= m)
      reuse->push_back(bench::render_video(dir, scenes[m].motion, frames, scenes[m].seed, scenes[m].kind));
    const auto s = track_scene((*reuse)[m], options, print, label(scenes[m]));
    auto& p = acc.pooled;
    p.errors_px.insert(p.errors_px.end(), s.errors_px.begin(), s.errors_px.end());
    p.visible += s.visible;
    p.visible_lost += s.visible_lost;
    p.occluded += s.occluded;
    p.occluded_none += s.occluded_none;
    p.worst_reacquire_frames = std::max(p.worst_reacquire_frames, s.worst_reacquire_frames);
    p.on_lookalike += s.on_lookalike;
  }
  return acc;
}

void check_score(const std::string& what, const bench::Score& s) {
  check((what + "median error").c_str(), bench::quantile(s.errors_px, 0.5), 1.5, true, "px");
  check((what + "95th percentile error").c_str(), bench::quantile(s.errors_px, 0.95), 4.0, true, "px");
  check((what + "occluded frames with no detection").c_str(),
        100.0 * s.occluded_none / std::max(s.occluded, 1), 95.0, false, "%");
  check((what + "frames to reacquire (worst)").c_str(), s.worst_reacquire_frames, 3.0, true, "fr");
}

std::vector<cv::Mat> decode_all(const fs::path& video) {
  auto cap = vision::open_video(video);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (cap.read(f)) frames.push_back(f.clone());
  return frames;
}

// The floor: what OpenCV's own sample does per frame (full-frame HSV, back projection, CamShift).
double bare_camshift_fps(const std::vector<cv::Mat>& frames, const vision::ColourModel& model, int reps) {
  const int ch[] = {0, 1};
  const float hr[] = {0, 180}, sr[] = {0, 256};
  const float* ranges[] = {hr, sr};
  cv::Rect window(frames[0].cols / 3, frames[0].rows / 3, 40, 40);
  cv::Mat hsv, bp;
  const double t0 = bench::thread_cpu_s();
  for (int r = 0; r < reps; ++r) {
    for (const auto& f : frames) {
      cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);
      cv::calcBackProject(&hsv, 1, ch, model.hist, bp, ranges);
      cv::CamShift(bp, window, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 10, 1));
      if (window.area() < 4) window = cv::Rect(f.cols / 3, f.rows / 3, 40, 40);
    }
  }
  const double s = bench::thread_cpu_s() - t0;
  return reps * static_cast<double>(frames.size()) / s;
}

void calibration(const fs::path& data) {
  std::vector<cv::Mat> images;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "left%02d.jpg", i);
    if (!fs::exists(data / name)) continue;  // the set has no left10.jpg
    const auto img = cv::imread((data / name).string(), cv::IMREAD_GRAYSCALE);
    if (!img.empty()) images.push_back(img);
  }
  if (images.empty()) {
    std::printf("  no chessboard images under %s (install opencv-doc)\n", data.string().c_str());
    g_ok = false;
    return;
  }
  vision::BoardSpec board;
  const auto ours = vision::calibrate_intrinsics(images, board);
  std::printf("  %zu images, %zu boards found; fx %.2f fy %.2f cx %.2f cy %.2f  k1 %.4f k2 %.4f\n",
              images.size(), ours.used.size(), ours.camera.K(0, 0), ours.camera.K(1, 1), ours.camera.K(0, 2),
              ours.camera.K(1, 2), ours.camera.dist(0), ours.camera.dist(1));
  check("RMS reprojection error", ours.rms_px, 0.5, true, "px");
  // Reference 1: the file OpenCV ships with the images (its calibration sample, fx = fy).
  cv::FileStorage fs((data / "left_intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat K_ref;
  if (fs.isOpened()) fs["camera_matrix"] >> K_ref;
  // Reference 2: cv::calibrateCamera here on the same images, the sample's way (own corner search).
  std::vector<std::vector<cv::Point2f>> ip;
  std::vector<std::vector<cv::Point3f>> op;
  for (const auto& img : images) {
    std::vector<cv::Point2f> c;
    if (!cv::findChessboardCorners(img, board.inner_corners, c)) continue;
    cv::cornerSubPix(img, c, {11, 11}, {-1, -1}, {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.1});
    ip.push_back(c);
    op.push_back(vision::board_points(board));
  }
  cv::Mat K2 = cv::Mat::eye(3, 3, CV_64F), d2;
  std::vector<cv::Mat> rv, tv;
  const double rms2 =
      cv::calibrateCamera(op, ip, images[0].size(), K2, d2, rv, tv, cv::CALIB_FIX_ASPECT_RATIO);
  std::printf(
      "  reference calibrateCamera (fix aspect, sample corners): fx %.2f fy %.2f cx %.2f cy %.2f RMS %.3f\n",
      K2.at<double>(0, 0), K2.at<double>(1, 1), K2.at<double>(0, 2), K2.at<double>(1, 2), rms2);
  auto rel = [&](const cv::Mat& K) {
    double worst = 0.0;
    const int idx[4][2] = {{0, 0}, {1, 1}, {0, 2}, {1, 2}};
    for (const auto& i : idx)
      worst = std::max(worst, std::abs(ours.camera.K(i[0], i[1]) / K.at<double>(i[0], i[1]) - 1.0));
    return 100.0 * worst;
  };
  if (!K_ref.empty()) {
    std::printf("  reference left_intrinsics.yml: fx %.2f fy %.2f cx %.2f cy %.2f\n", K_ref.at<double>(0, 0),
                K_ref.at<double>(1, 1), K_ref.at<double>(0, 2), K_ref.at<double>(1, 2));
    check("worst of fx fy cx cy vs left_intrinsics.yml", rel(K_ref), 1.0, true, "%");
  }
  check("worst of fx fy cx cy vs calibrateCamera here", rel(K2), 1.0, true, "%");
}

void part_accuracy(const fs::path& dir, int video_frames, std::vector<bench::RenderedVideo>& videos,
                   std::vector<bench::RenderedVideo>& lookalike_videos) {
  std::printf(
      "1. centroid vs projected wrist, this tracker (normalised lighting, anchored adaptive model):\n");
  const auto acc = accuracy(dir, kScenes, {}, true, &videos, video_frames);
  const auto& p = acc.pooled;
  check("median error (all motions)", bench::quantile(p.errors_px, 0.5), 1.5, true, "px");
  check("95th percentile error", bench::quantile(p.errors_px, 0.95), 4.0, true, "px");
  check("occluded frames with no detection", 100.0 * p.occluded_none / std::max(p.occluded, 1), 95.0, false,
        "%");
  check("frames to reacquire after an occlusion (worst)", p.worst_reacquire_frames, 3.0, true, "fr");
  check("visible frames without detection", 100.0 * p.visible_lost / std::max(p.visible, 1), 2.0, true, "%");
  std::printf("\n   the paper's setting on the same videos (fixed model, no normalisation, pixel mean):\n");
  vision::TrackerOptions paper;
  paper.model_update_rate = 0.0;
  paper.normalise_lighting = false;
  paper.centroid = vision::CentroidMethod::kPixelMean;
  const auto base = accuracy(dir, kScenes, paper, true, &videos, video_frames);
  std::printf("   pooled: median %.2f px  p95 %.2f px  lost while visible %.1f %%\n",
              bench::quantile(base.pooled.errors_px, 0.5), bench::quantile(base.pooled.errors_px, 0.95),
              100.0 * base.pooled.visible_lost / std::max(base.pooled.visible, 1));

  std::printf(
      "\n1b. objects of the band's exact colour in view (issue 17), tracked from the colour samples without\n"
      "    the fusion's gate: a cushion 3x the band's area beside the wrist's path; the other hand in a\n"
      "    glove of that colour crossing 50 px from the band, once while the band is hidden; the band\n"
      "    hidden for 1 s beside the cushion:\n");
  std::vector<bench::Score> scores;
  std::vector<const char*> names;
  for (const auto& sc : kLookalikeScenes) {
    lookalike_videos.push_back(bench::render_video(dir, sc.motion, video_frames, sc.seed, sc.kind));
    scores.push_back(track_scene(lookalike_videos.back(), {}, true, label(sc)));
    names.push_back(vision::scene_name(sc.kind));
    const std::string what = std::string(names.back()) + ": ";
    check_score(what, scores.back());
    check((what + "frames reporting the look-alike").c_str(), scores.back().on_lookalike, 0.0, true, "fr");
  }
  bench::false_lock_rate(scores, check);
  std::printf(
      "\n1c. the vision node's start without colour samples (a model saved without the band's region), on\n"
      "    the same videos: without a gate it must refuse to guess between look-alikes; with the fusion's\n"
      "    gate (the wrist 2 cm off the truth plus 1 cm noise, 3 cm sigma) it starts on the band:\n");
  bench::start_without_samples(lookalike_videos, names, check);
}

void part_speed(const bench::RenderedVideo& circle, const bench::RenderedVideo& moving) {
  std::printf("\n2. speed, one core (this thread's CPU time), frames decoded in memory:\n");
  const auto frames = decode_all(circle.video);
  const auto model = vision::model_from_video(circle.video, circle.samples);
  const double ours = bench::tracker_fps(frames, model, circle.samples, 5);
  const double bare = bare_camshift_fps(frames, model, 5);
  std::printf("  bare calcBackProject + CamShift (full frame): %8.0f frames/s\n", bare);
  check("tracker (ROI, lost logic, lighting, model update)", ours, 400.0, false, "fps");
  check("ratio tracker / bare loop", ours / bare, 2.0, false, "");
  // The video with the glove crossing: more whole-frame searches (look-alikes, the band hidden
  // beside one); its own bare loop, measured right after, as the load of a shared machine drifts.
  const auto moving_frames = decode_all(moving.video);
  const auto moving_model = vision::model_from_video(moving.video, moving.samples);
  const double ours_moving = bench::tracker_fps(moving_frames, moving_model, moving.samples, 5);
  const double bare_moving = bare_camshift_fps(moving_frames, moving_model, 5);
  std::printf("  the moving look-alike's video: tracker %.0f frames/s, bare loop %.0f frames/s\n",
              ours_moving, bare_moving);
  check("ratio tracker / bare loop, moving look-alike", ours_moving / bare_moving, 2.0, false, "");
  bench::lookalike_search_cost(moving_frames, moving);
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core
  int64_t frames_option = 300;
  live::Options opts("armtrack-bench-vision",
                     "The vision targets on rendered videos and OpenCV's chessboards; exits 1 on a miss.");
  opts.add("frames", frames_option, "frames per rendered video (at least 60; the targets are for 300)");
  double e2e_seconds = 20.0;
  opts.add("e2e-duration", e2e_seconds,
           "seconds of each sim --video session of part 5 (at least 5; the targets are for 20 or more)");
  std::string parts = "12345";
  opts.add("parts", parts, "which parts to run, e.g. 15 (default all: 12345)");
  opts.allow_positionals("[CHESSBOARD_DIR]   opencv-doc's left*.jpg");
  if (const auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  if (frames_option < 60 || frames_option > 100000) {
    std::fprintf(stderr,
                 "armtrack-bench-vision: --frames: expected a whole number from 60 to 100000, got %lld\n",
                 static_cast<long long>(frames_option));
    return 2;
  }
  if (!(e2e_seconds >= 5.0 && e2e_seconds <= 3600.0)) {
    std::fprintf(stderr, "armtrack-bench-vision: --e2e-duration: expected seconds from 5 to 3600, got %g\n",
                 e2e_seconds);
    return 2;
  }
  if (opts.positionals().size() > 1) {
    std::fprintf(stderr, "armtrack-bench-vision: expected at most one CHESSBOARD_DIR, got %zu\n",
                 opts.positionals().size());
    return 2;
  }
  const fs::path data = opts.positionals().empty() ? fs::path("/usr/share/doc/opencv-doc/examples/data")
                                                   : fs::path(opts.positionals()[0]);
  const int video_frames = static_cast<int>(frames_option);
  const auto want = [&](char part) { return parts.find(part) != std::string::npos; };
  const fs::path dir = fs::temp_directory_path() / ("armtrack-bench-vision-" + std::to_string(::getpid()));
  fs::create_directories(dir);

  std::printf(
      "armtrack-bench-vision: rendered 640x480 videos, %d frames each, lighting drift -1/3 brightness\n"
      "and +1/3 colour temperature, two 15-frame occlusions, MJPG, a similar-coloured distractor\n\n",
      video_frames);
  std::vector<bench::RenderedVideo> videos, lookalike_videos;
  if (want('1')) part_accuracy(dir, video_frames, videos, lookalike_videos);
  if (want('2') || want('4')) {
    // Parts 2 and 4 use the circle's video (and 2 the moving look-alike's) of part 1.
    if (videos.empty())
      videos.push_back(bench::render_video(dir, kScenes[0].motion, video_frames, kScenes[0].seed));
    if (lookalike_videos.size() < 2) {
      const Scene& m = kLookalikeScenes[1];
      lookalike_videos.resize(2, bench::render_video(dir, m.motion, video_frames, m.seed, m.kind));
    }
  }
  if (want('2')) part_speed(videos[0], lookalike_videos[1]);
  if (want('3')) {
    std::printf("\n3. calibration on %s/left*.jpg (9x6, 25 mm):\n", data.string().c_str());
    calibration(data);
  }
  if (want('4')) {
    std::printf(
        "\n4. the vision node (separate process) on the circle video at its 25 frames/s, loopback DDS:\n");
    const auto nl = bench::measure_node_latency(dir, videos[0]);
    if (!nl.error.empty()) {
      std::printf("  could not measure: %s\n", nl.error.c_str());
      g_ok = false;
    } else {
      std::printf("  %zu detections received at %.1f /s\n", nl.frames, nl.rate_hz);
      std::printf("  grab -> published (the node's NodeHealth):      p50 %6.2f ms  p99 %6.2f ms\n",
                  nl.grab_to_publish_p50_ms, nl.grab_to_publish_p99_ms);
      std::printf(
          "  exposure time -> Detection received here:       p50 %6.2f ms  p99 %6.2f ms  max %6.2f ms\n",
          nl.exposure_to_receipt_p50_ms, nl.exposure_to_receipt_p99_ms, nl.exposure_to_receipt_max_ms);
      check("frame period left after the slowest frame (p99)", 40.0 - nl.exposure_to_receipt_p99_ms, 0.0,
            false, "ms");
    }
  }
  if (want('5')) {
    std::printf(
        "\n5. end to end from pixels: sim --video (seed 1, %.0f s) -> track -> fuse (ekf-lm), against fuse "
        "on\n"
        "   the simulator's own detections (4 px noise) of the same session; RMSE after the first second:\n",
        e2e_seconds);
    const std::pair<const char*, const char*> e2e[] = {{"circle", "default"},
                                                       {"rectangle", "default"},
                                                       {"reach", "default"},
                                                       {"circle", "lookalike-static"}};
    std::map<std::string, bench::EndToEnd> without_lookalike;  // by pattern
    for (const auto& [pattern_name, scene] : e2e) {
      const std::string pattern =
          std::string(pattern_name) + (std::string(scene) == "default" ? "" : std::string(", ") + scene);
      const auto e = bench::measure_end_to_end(dir, pattern_name, e2e_seconds, scene);
      if (!e.error.empty()) {
        std::printf("  %-9s could not measure: %s\n", pattern.c_str(), e.error.c_str());
        g_ok = false;
        continue;
      }
      std::printf(
          "  %-9s %zu frames, band found in %zu; wrist %.2f cm from pixels vs %.2f simulated, elbow %.2f vs "
          "%.2f\n",
          pattern.c_str(), e.frames, e.detections, e.wrist_rmse_pixels_cm, e.wrist_rmse_simulated_cm,
          e.elbow_rmse_pixels_cm, e.elbow_rmse_simulated_cm);
      std::printf("  %-9s smoothed (offline): wrist %.2f cm from pixels vs %.2f simulated\n", "",
                  e.wrist_rmse_pixels_smoothed_cm, e.wrist_rmse_simulated_smoothed_cm);
      if (std::string(scene) == "default") {
        without_lookalike[pattern_name] = e;
      } else if (const auto it = without_lookalike.find(pattern_name); it != without_lookalike.end()) {
        // The same session rendered without the look-alike: what the look-alike itself costs.
        std::printf(
            "  %-9s the look-alike's own cost (vs the same session without it): %+.2f cm, smoothed %+.2f "
            "cm\n",
            "", e.wrist_rmse_pixels_cm - it->second.wrist_rmse_pixels_cm,
            e.wrist_rmse_pixels_smoothed_cm - it->second.wrist_rmse_pixels_smoothed_cm);
        // What the tracker's handling of the look-alike adds, whatever the causal filter does with
        // the same detections (its root choice is issue 16's): held to the same 0.3 cm.
        check(("  " + pattern + ": the look-alike's own cost").c_str(),
              e.wrist_rmse_pixels_cm - it->second.wrist_rmse_pixels_cm, 0.3, true, "cm");
      }
      const std::string what = "  " + pattern + ": wrist from pixels minus simulated";
      check(what.c_str(), e.wrist_rmse_pixels_cm - e.wrist_rmse_simulated_cm, 0.3, true, "cm");
    }
  }

  std::error_code ec;
  fs::remove_all(dir, ec);
  std::printf("\n%s\n", g_ok ? "all vision targets met" : "some vision targets MISSED");
  return g_ok ? 0 : 1;
}
