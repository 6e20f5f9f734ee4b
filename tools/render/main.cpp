// armtrack render SESSION_DIR: the webcam video of a simulated session folder. Reads truth.csv,
// camera.yaml, subject.yaml and the detections.csv times (one frame per row; rows with empty u,v get
// an occluder over the wrist), and writes video.avi (MJPG), frames.csv (frame,t), colour_samples.csv
// (frame,x,y: points on the band in the first visible frames) and wrist_px.csv (the projected wrist
// per frame and the box of an object of the band's colour in view, for scoring). --scene adds such
// objects (issue 17): a cushion on the wall, the other hand in a glove, the band hidden for 1 s.
#include <armtrack/io/session_folder.hpp>
#include <armtrack/version.hpp>
#include <armtrack/vision/camera_cv.hpp>
#include <armtrack/vision/frames_csv.hpp>
#include <armtrack/vision/offline.hpp>
#include <armtrack/vision/scene.hpp>

#include <opencv2/videoio.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace fs = std::filesystem;
using namespace armtrack;

namespace {

constexpr const char* kUsage =
    "usage: armtrack render SESSION_DIR [--seed N] [--no-drift] [--no-distractor] [--scene NAME]\n"
    "                       [--time-offset S] [-o OUT_DIR]\n"
    "  --seed N         background layout and noise (default 1)\n"
    "  --no-drift       constant lighting (default: brightness -1/3, colour temperature +1/3)\n"
    "  --no-distractor  no similar-coloured object in the background\n"
    "  --scene NAME     default | lookalike-static (a cushion of the band's exact colour, 3x its\n"
    "                   area, near the wrist's path) | lookalike-moving (the other hand in a glove of\n"
    "                   the band's colour crossing near it twice) | lookalike-hidden (the cushion,\n"
    "                   and the band hidden for 1 s in the middle)\n"
    "  --time-offset S  the detection stamps run S seconds late: frames show truth at t - S\n"
    "  -o OUT_DIR       where to write (default SESSION_DIR)\n"
    "writes video.avi, frames.csv, colour_samples.csv, wrist_px.csv\n";

struct Args {
  fs::path session;
  fs::path out;
  vision::SceneOptions scene;
  vision::SceneKind kind = vision::SceneKind::kDefault;
  double time_offset_s = 0.0;
};

bool parse_number(std::string_view s, double& x) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    double x = 0.0;
    auto next = [&]() -> std::string_view { return i + 1 < argc ? argv[++i] : std::string_view(); };
    if (arg == "--seed") {
      if (!parse_number(next(), x) || x < 0) return "--seed: expected a non-negative integer";
      a.scene.seed = static_cast<std::uint64_t>(x);
    } else if (arg == "--no-drift") {
      a.scene.brightness_drift = a.scene.warmth_drift = 0.0;
    } else if (arg == "--no-distractor") {
      a.scene.distractor = false;
    } else if (arg == "--scene") {
      const auto v = next();
      const auto kind = vision::parse_scene(v);
      if (!kind)
        return "--scene: expected default, lookalike-static, lookalike-moving or lookalike-hidden, got '" +
               std::string(v) + "'";
      a.kind = *kind;
    } else if (arg == "--time-offset") {
      if (!parse_number(next(), x)) return "--time-offset: expected seconds";
      a.time_offset_s = x;
    } else if (arg == "-o") {
      const auto v = next();
      if (v.empty()) return "-o: expected a directory";
      a.out = v;
    } else if (!arg.empty() && arg[0] == '-') {
      return "unknown option '" + std::string(arg) + "'";
    } else if (a.session.empty()) {
      a.session = arg;
    } else {
      return "unexpected argument '" + std::string(arg) + "'";
    }
  }
  if (a.session.empty()) return "expected SESSION_DIR";
  if (a.out.empty()) a.out = a.session;
  return {};
}

// Linear interpolation of the joints at t (clamped at the ends); truth is in time order.
vision::ScenePose pose_at(const std::vector<est::TruthSample>& truth, double t) {
  auto it = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const est::TruthSample& s, double x) { return s.t < x; });
  if (it == truth.begin()) it = truth.begin() + 1;
  if (it == truth.end()) it = truth.end() - 1;
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = std::clamp((t - a.t) / std::max(b.t - a.t, 1e-9), 0.0, 1.0);
  vision::ScenePose p;
  p.p_shoulder_W = (1 - w) * a.p_shoulder_W + w * b.p_shoulder_W;
  p.p_elbow_W = (1 - w) * a.p_elbow_W + w * b.p_elbow_W;
  p.p_wrist_W = (1 - w) * a.p_wrist_W + w * b.p_wrist_W;
  return p;
}

int run(const Args& a) {
  const auto truth = io::read_truth_csv(a.session / "truth.csv");
  const auto camera = io::read_camera_yaml(a.session / "camera.yaml");
  const auto subject = io::read_subject_yaml(a.session / "subject.yaml");
  const auto detections = io::read_detections_csv(a.session / "detections.csv");
  if (truth.size() < 2)
    throw vision::VisionError((a.session / "truth.csv").string() + ": expected at least 2 rows");
  if (detections.empty())
    throw vision::VisionError((a.session / "detections.csv").string() +
                              ": expected rows (one per frame), got none");
  fs::create_directories(a.out);

  const double t0 = detections.front().t, t1 = detections.back().t;
  const double fps =
      detections.size() > 1 ? static_cast<double>(detections.size() - 1) / std::max(t1 - t0, 1e-6) : 25.0;
  const cv::Size image(camera.image_width, camera.image_height);
  std::vector<cv::Point2d> path;         // the projected wrist at every frame
  std::vector<vision::ScenePose> poses;  // one a second, where the body is
  const std::size_t per_second = static_cast<std::size_t>(std::max(std::lround(fps), 1L));
  for (const auto& d : detections) {
    const auto pose = pose_at(truth, d.t - a.time_offset_s);
    const auto& w = pose.p_wrist_W;
    if (path.size() % per_second == 0) poses.push_back(pose);
    path.push_back(vision::project_world(camera, {cv::Point3d(w.x(), w.y(), w.z())})[0]);
  }
  const auto plan =
      vision::plan_scene(a.kind, path, image, vision::nominal_band_area_px(camera, a.scene, poses.front()),
                         fps, vision::SceneRenderer(camera, subject, a.scene).body_mask(poses));
  vision::SceneOptions scene = a.scene;
  scene.distractor = scene.distractor && plan.distractor;
  vision::SceneRenderer renderer(camera, subject, scene);
  std::vector<cv::Point2d> sparse;  // the wrist path at every 10th truth row
  for (std::size_t i = 0; i < truth.size(); i += 10) {
    const auto& w = truth[i].p_wrist_W;
    sparse.push_back(vision::project_world(camera, {cv::Point3d(w.x(), w.y(), w.z())})[0]);
  }
  renderer.set_distractor_px(vision::place_distractor(sparse, image, 45.0));
  renderer.set_lookalikes(plan.lookalikes);

  const fs::path video_path = a.out / "video.avi";
  cv::VideoWriter writer = vision::open_mjpeg_writer(video_path, std::round(fps), image);

  std::vector<vision::FrameTime> frames;
  std::vector<vision::ColourSample> samples;
  std::FILE* wrist = std::fopen((a.out / "wrist_px.csv").string().c_str(), "w");
  if (!wrist) throw vision::VisionError((a.out / "wrist_px.csv").string() + ": cannot open for writing");
  std::fprintf(
      wrist, "frame,t,u,v,occluded,band_u,band_v,band_px,lookalike_x,lookalike_y,lookalike_w,lookalike_h\n");
  int visible = 0;
  for (std::size_t k = 0; k < detections.size(); ++k) {
    const double t = detections[k].t;
    const bool occluded = !detections[k].uv_px.has_value() || plan.hidden(static_cast<int>(k));
    const double drift = (t - t0) / std::max(t1 - t0, 1e-9);
    const auto f = renderer.render(pose_at(truth, t - a.time_offset_s), drift, occluded, static_cast<int>(k));
    writer.write(f.bgr);
    frames.push_back({static_cast<int>(k), t});
    // Colour samples: the band's innermost pixel in every 3rd of the first visible frames, as a user
    // would click them.
    if (!occluded && f.band_pixels > 40 && samples.size() < 5 && visible++ % 3 == 0) {
      samples.push_back({static_cast<int>(k), f.band_inner_px});
    }
    std::fprintf(wrist, "%zu,%.6f,%.3f,%.3f,%d,%.3f,%.3f,%.1f,", k, t, f.wrist_px.x, f.wrist_px.y,
                 occluded ? 1 : 0, f.band_centroid_px.x, f.band_centroid_px.y, f.band_pixels);
    // The largest look-alike in view (empty cells when there is none).
    cv::Rect box;
    for (const auto& b : f.lookalike_boxes_px)
      if (b.area() > box.area()) box = b;
    if (box.area() > 0)
      std::fprintf(wrist, "%d,%d,%d,%d\n", box.x, box.y, box.width, box.height);
    else
      std::fprintf(wrist, ",,,\n");
  }
  std::fclose(wrist);
  writer.release();
  vision::write_frames_csv(a.out / "frames.csv", frames);
  vision::write_colour_samples_csv(a.out / "colour_samples.csv", samples);
  std::printf(
      "armtrack render %s: %s scene, %zu frames at %.1f Hz -> %s (+ frames.csv, colour_samples.csv, "
      "wrist_px.csv)\n",
      kVersion, vision::scene_name(a.kind), frames.size(), fps, video_path.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (argc > 1 && (std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (const auto err = parse_args(argc, argv, a); !err.empty()) {
    std::fprintf(stderr, "armtrack render: %s\n%s", err.c_str(), kUsage);
    return 2;
  }
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack render: %s\n", e.what());
    return 1;
  }
}
