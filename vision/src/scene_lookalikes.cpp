// Objects of the band's exact colour in the rendered scene (issue 17): where to put them and how they
// look. See scene.hpp.
#include <armtrack/vision/camera_cv.hpp>
#include <armtrack/vision/scene.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace armtrack::vision {

namespace {

constexpr uchar kLabelLookalike = 3;  // scene.cpp: 1 band, 2 anything else

// One filled part of a shape, in units of the shape's half width / half height around its centre.
struct Part {
  cv::Point2d centre;  // units
  cv::Size2d half;     // units
  double angle_deg;
};

// A cushion: one rounded block. A glove: the palm, four fingers and the thumb.
std::vector<Part> parts_of(SceneLookalike::Shape shape) {
  if (shape == SceneLookalike::Shape::kCushion) return {{{0, 0}, {1.0, 1.0}, 0.0}};
  return {{{0.0, 0.25}, {0.72, 0.62}, 0.0},     {{-0.5, -0.55}, {0.14, 0.42}, -8.0},
          {{-0.17, -0.65}, {0.15, 0.35}, -3.0}, {{0.17, -0.63}, {0.15, 0.36}, 3.0},
          {{0.48, -0.5}, {0.13, 0.33}, 10.0},   {{0.8, 0.3}, {0.14, 0.34}, 45.0}};
}

// Superellipse outline (exponent 4 for the cushion's rounded corners, 2 = ellipse for the glove's
// parts) at `scale` of the part's size, in output pixels of a canvas `ss` times the image.
std::vector<cv::Point> outline(const Part& part, cv::Point2d centre_px, cv::Size2d size_px, double scale,
                               double exponent, int ss) {
  const double a = part.half.width * size_px.width / 2.0 * scale;
  const double b = part.half.height * size_px.height / 2.0 * scale;
  const double c = std::cos(part.angle_deg * CV_PI / 180.0), s = std::sin(part.angle_deg * CV_PI / 180.0);
  const cv::Point2d o =
      centre_px + cv::Point2d(part.centre.x * size_px.width / 2.0, part.centre.y * size_px.height / 2.0);
  std::vector<cv::Point> pts;
  for (int i = 0; i < 48; ++i) {
    const double th = 2.0 * CV_PI * i / 48;
    const double ct = std::cos(th), st = std::sin(th);
    const double x = a * std::copysign(std::pow(std::abs(ct), 2.0 / exponent), ct);
    const double y = b * std::copysign(std::pow(std::abs(st), 2.0 / exponent), st);
    const cv::Point2d p = o + cv::Point2d(c * x - s * y, s * x + c * y);
    pts.emplace_back(cvRound(p.x * ss + (ss - 1) / 2.0), cvRound(p.y * ss + (ss - 1) / 2.0));
  }
  return pts;
}

// Draws the shape at `centre_px`: brightness-only shading (a darker rim, a lit middle offset towards
// the light), so every pixel has the albedo's hue and saturation, as the band's do.
void draw_shape(cv::Mat& canvas, SceneLookalike::Shape shape, cv::Point2d centre_px, cv::Size2d size_px,
                const cv::Scalar& albedo, int ss, bool shaded = true) {
  const double exponent = shape == SceneLookalike::Shape::kCushion ? 4.0 : 2.0;
  const struct {
    double scale, gain;
    cv::Point2d shift;
  } layers[] = {{1.0, 0.66, {0, 0}}, {0.8, 0.8, {-0.04, -0.05}}, {0.5, 0.95, {-0.08, -0.1}}};
  for (const auto& layer : layers) {
    for (const auto& part : parts_of(shape)) {
      const cv::Point2d c =
          centre_px + cv::Point2d(layer.shift.x * size_px.width, layer.shift.y * size_px.height);
      const std::vector<std::vector<cv::Point>> poly = {outline(part, c, size_px, layer.scale, exponent, ss)};
      cv::fillPoly(canvas, poly, shaded ? albedo * layer.gain : albedo, cv::LINE_8);
    }
    if (!shaded) return;  // a mask: the outline is all
  }
}

// The drawn shape's area at image resolution, px.
double shape_area_px(SceneLookalike::Shape shape, cv::Size2d size_px) {
  const int w = static_cast<int>(size_px.width * 2 + 8), h = static_cast<int>(size_px.height * 2 + 8);
  cv::Mat mask = cv::Mat::zeros(h, w, CV_8UC3);
  draw_shape(mask, shape, {w / 2.0, h / 2.0}, size_px, cv::Scalar(255, 255, 255), 1, false);
  cv::Mat grey;
  cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey);
}

// Scales `size_px` so that the shape covers `area_px`.
cv::Size2d size_for_area(SceneLookalike::Shape shape, cv::Size2d size_px, double area_px) {
  for (int i = 0; i < 3; ++i) size_px *= std::sqrt(area_px / std::max(shape_area_px(shape, size_px), 1.0));
  return size_px;
}

}  // namespace

void SceneRenderer::set_lookalikes(std::vector<SceneLookalike> lookalikes) {
  lookalikes_ = std::move(lookalikes);
}

void SceneRenderer::draw_lookalikes(cv::Mat& canvas, cv::Mat& labels, SceneLookalike::Shape shape,
                                    int frame) const {
  for (const auto& l : lookalikes_) {
    if (l.shape != shape || frame < l.first_frame || frame > l.last_frame) continue;
    const cv::Point2d c = l.centre_at(frame);
    draw_shape(canvas, l.shape, c, l.size_px, options_.band_bgr, options_.supersample);
    draw_shape(labels, l.shape, c, l.size_px, cv::Scalar(kLabelLookalike), options_.supersample, false);
  }
}

std::vector<cv::Rect> SceneRenderer::visible_lookalikes(const cv::Mat& labels, int frame) const {
  const int ss = options_.supersample;
  const cv::Rect all(0, 0, labels.cols, labels.rows);
  std::vector<cv::Rect> out;
  for (const auto& l : lookalikes_) {
    if (frame < l.first_frame || frame > l.last_frame) continue;
    const cv::Point2d c = l.centre_at(frame);
    const cv::Rect drawn =
        cv::Rect(cvFloor((c.x - l.size_px.width / 2) * ss) - ss,
                 cvFloor((c.y - l.size_px.height / 2) * ss) - ss, cvCeil(l.size_px.width * ss) + 2 * ss,
                 cvCeil(l.size_px.height * ss) + 2 * ss) &
        all;
    if (drawn.area() <= 0) continue;
    // What is left of it in front of everything drawn later (the body, the occluder).
    const cv::Rect seen = cv::boundingRect(labels(drawn) == kLabelLookalike);
    if (seen.area() <= 0) continue;
    out.emplace_back((drawn.x + seen.x) / ss, (drawn.y + seen.y) / ss, (seen.width + ss - 1) / ss,
                     (seen.height + ss - 1) / ss);
  }
  return out;
}

double nominal_band_area_px(const est::CameraModel& camera, const SceneOptions& options,
                            const ScenePose& pose) {
  // The band seen side on: its diameter times its width, at the wrist's depth.
  const double z = (camera.R_cw * pose.p_wrist_W + camera.t_cw).z();
  const double f = camera.K(0, 0);
  return (2.0 * options.band_radius_m * f / z) * (options.band_width_m * f / z);
}

SceneLookalike static_lookalike(const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                                double band_area_px, double area_ratio, double clearance_px,
                                const cv::Mat& body) {
  SceneLookalike l;
  l.shape = SceneLookalike::Shape::kCushion;
  l.size_px = size_for_area(l.shape, {30.0, 25.0}, area_ratio * band_area_px);
  l.centre_px = place_distractor(wrist_path_px, image, clearance_px + l.size_px.width / 2, body,
                                 static_cast<int>(l.size_px.width / 2) + 4);
  return l;
}

SceneLookalike glove_crossing(const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                              double band_area_px, double area_ratio, int crossing_frame,
                              double speed_px_per_frame, double clearance_px) {
  SceneLookalike l;
  l.shape = SceneLookalike::Shape::kGlove;
  l.size_px = size_for_area(l.shape, {30.0, 34.0}, area_ratio * band_area_px);
  const int k = std::clamp(crossing_frame, 0, static_cast<int>(wrist_path_px.size()) - 1);
  const cv::Point2d w = wrist_path_px[static_cast<std::size_t>(k)];
  // In view while it crosses the image: from the left edge to the right one.
  const int half_frames =
      static_cast<int>(std::ceil((image.width / 2.0 + l.size_px.width) / std::abs(speed_px_per_frame)));
  l.first_frame = k - half_frames;
  l.last_frame = k + half_frames;
  l.velocity_px_per_frame = {speed_px_per_frame, 0.0};
  // Below the wrist (or above it when there is no room), the nearest offset that keeps the
  // clearance from the wrist at every frame it is in view.
  for (const double sign : {1.0, -1.0}) {
    for (double dy = clearance_px; dy < image.height; dy += 2.0) {
      l.centre_px = cv::Point2d(w.x - speed_px_per_frame * (k - l.first_frame), w.y + sign * dy);
      if (l.centre_px.y < l.size_px.height / 2 || l.centre_px.y > image.height - l.size_px.height / 2) break;
      double nearest = std::numeric_limits<double>::infinity();
      for (int f = std::max(l.first_frame, 0);
           f <= l.last_frame && f < static_cast<int>(wrist_path_px.size()); ++f)
        nearest = std::min(nearest, cv::norm(l.centre_at(f) - wrist_path_px[static_cast<std::size_t>(f)]));
      if (nearest >= clearance_px) return l;
    }
  }
  return l;
}

namespace {
constexpr struct {
  SceneKind kind;
  const char* name;
} kScenes[] = {{SceneKind::kDefault, "default"},
               {SceneKind::kLookalikeStatic, "lookalike-static"},
               {SceneKind::kLookalikeMoving, "lookalike-moving"},
               {SceneKind::kLookalikeHidden, "lookalike-hidden"}};
}  // namespace

std::optional<SceneKind> parse_scene(std::string_view name) {
  for (const auto& s : kScenes)
    if (name == s.name) return s.kind;
  return std::nullopt;
}

const char* scene_name(SceneKind kind) {
  for (const auto& s : kScenes)
    if (kind == s.kind) return s.name;
  return "default";
}

ScenePlan plan_scene(SceneKind kind, const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                     double band_area_px, double fps, const cv::Mat& body) {
  ScenePlan plan;
  if (kind == SceneKind::kDefault || wrist_path_px.empty()) return plan;
  plan.distractor = false;  // the look-alike takes its place (place_distractor would put both there)
  const int n = static_cast<int>(wrist_path_px.size());
  if (kind == SceneKind::kLookalikeMoving) {
    // Twice across, 0.5 m/s at 2 m: once while the hand hides the band (the benchmark's first
    // occlusion is at n/3), once in view; 50 px centre to centre at the nearest, about 20 px of wall
    // between the glove's edge and the band's.
    const double speed = 0.5 * 600.0 / 2.0 / fps;
    plan.lookalikes.push_back(
        glove_crossing(wrist_path_px, image, band_area_px, 3.0, n / 3 + 7, speed, 50.0));
    plan.lookalikes.push_back(
        glove_crossing(wrist_path_px, image, band_area_px, 3.0, n * 3 / 5, -speed, 50.0));
    return plan;
  }
  plan.lookalikes.push_back(static_lookalike(wrist_path_px, image, band_area_px, 3.0, 40.0, body));
  if (kind == SceneKind::kLookalikeHidden) {
    plan.hidden_from = n / 2 - static_cast<int>(std::lround(fps / 2));
    plan.hidden_to = plan.hidden_from + static_cast<int>(std::lround(fps));  // 1 s
  }
  return plan;
}

}  // namespace armtrack::vision
