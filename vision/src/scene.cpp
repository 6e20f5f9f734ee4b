#include <armtrack/vision/camera_cv.hpp>
#include <armtrack/vision/colour_model.hpp>
#include <armtrack/vision/scene.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

namespace armtrack::vision {

namespace {

constexpr int kShift = 4;  // fixed-point bits for sub-pixel polygon vertices
constexpr uchar kLabelBand = 1;
constexpr uchar kLabelOther = 2;

cv::Point3d cvp(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// Draws projected polygons into the supersampled canvas and a label image (which pixels are band).
struct Painter {
  const est::CameraModel& camera;
  int ss;
  cv::Mat& canvas;
  cv::Mat& labels;
  Eigen::Vector3d c_W;  // camera centre
  Eigen::Vector3d light_W;

  cv::Point hi(const cv::Point2d& p) const {
    const double k = static_cast<double>(1 << kShift);
    return {cvRound((p.x * ss + (ss - 1) / 2.0) * k), cvRound((p.y * ss + (ss - 1) / 2.0) * k)};
  }
  bool fill(const std::vector<cv::Point2d>& uv, const cv::Scalar& colour, uchar label) const {
    std::vector<cv::Point> pts;
    for (const auto& p : uv) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
      pts.push_back(hi(p));
    }
    cv::fillConvexPoly(canvas, pts, colour, cv::LINE_8, kShift);
    cv::fillConvexPoly(labels, pts, cv::Scalar(label), cv::LINE_8, kShift);
    return true;
  }
  cv::Scalar shade(const cv::Scalar& albedo, const Eigen::Vector3d& n_W, double ambient) const {
    const double s = ambient + (1.0 - ambient) * std::max(0.0, n_W.dot(light_W));
    return albedo * s;
  }
  // A (truncated cone) cylinder from A to B: front-facing side quads, then the caps that face the
  // camera. Shaded per quad, so a band looks like a band.
  void cylinder(const Eigen::Vector3d& A, const Eigen::Vector3d& B, double rA, double rB,
                const cv::Scalar& albedo, uchar label, double ambient, bool caps) const {
    constexpr int kN = 28;
    const Eigen::Vector3d a = (B - A).normalized();
    const Eigen::Vector3d e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < kN; ++i) {
      const double th = 2.0 * CV_PI * i / kN;
      const Eigen::Vector3d d = std::cos(th) * e1 + std::sin(th) * e2;
      pts.push_back(cvp(A + rA * d));
      pts.push_back(cvp(B + rB * d));
    }
    const auto uv = project_world(camera, pts);
    for (int i = 0; i < kN; ++i) {
      const int j = (i + 1) % kN;
      const double th = 2.0 * CV_PI * (i + 0.5) / kN;
      const Eigen::Vector3d n = std::cos(th) * e1 + std::sin(th) * e2;
      const Eigen::Vector3d mid = 0.5 * (A + B) + 0.5 * (rA + rB) * n;
      if (n.dot(c_W - mid) <= 0.0) continue;
      fill({uv[2 * i], uv[2 * j], uv[2 * j + 1], uv[2 * i + 1]}, shade(albedo, n, ambient), label);
    }
    if (!caps) return;
    for (int end = 0; end < 2; ++end) {
      const Eigen::Vector3d& P = end == 0 ? A : B;
      const Eigen::Vector3d n = end == 0 ? -a : a;
      if (n.dot(c_W - P) <= 0.0) continue;
      std::vector<cv::Point2d> ring;
      for (int i = 0; i < kN; ++i) ring.push_back(uv[2 * i + end]);
      fill(ring, shade(albedo, n, ambient), label);
    }
  }
  void sphere(const Eigen::Vector3d& P, double r, const cv::Scalar& albedo, uchar label) const {
    // Concentric discs, darker outside: a cheap Lambertian ball.
    const Eigen::Vector3d v = (c_W - P).normalized();
    const Eigen::Vector3d e1 = v.unitOrthogonal(), e2 = v.cross(e1);
    for (int k = 0; k < 4; ++k) {
      const double rk = r * (1.0 - 0.22 * k);
      std::vector<cv::Point3d> pts;
      for (int i = 0; i < 24; ++i) {
        const double th = 2.0 * CV_PI * i / 24;
        pts.push_back(cvp(P + rk * (std::cos(th) * e1 + std::sin(th) * e2)));
      }
      fill(project_world(camera, pts), albedo * (0.6 + 0.13 * k), label);
    }
  }
  void box(const Eigen::Vector3d& c, const Eigen::Matrix3d& half_axes, const cv::Scalar& albedo,
           uchar label) const {
    for (int f = 0; f < 6; ++f) {
      const int ax = f / 2;
      const double sgn = f % 2 == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d n = sgn * half_axes.col(ax).normalized();
      const Eigen::Vector3d fc = c + sgn * half_axes.col(ax);
      if (n.dot(c_W - fc) <= 0.0) continue;
      const Eigen::Vector3d u = half_axes.col((ax + 1) % 3), w = half_axes.col((ax + 2) % 3);
      const std::vector<cv::Point3d> pts = {cvp(fc + u + w), cvp(fc + u - w), cvp(fc - u - w),
                                            cvp(fc - u + w)};
      fill(project_world(camera, pts), shade(albedo, n, 0.5), label);
    }
  }
};

struct Primitive {
  double depth_m;
  std::function<void(const Painter&)> draw;
};

const cv::Scalar kSkin(105, 140, 195);
const cv::Scalar kShirt(150, 95, 70);
const cv::Scalar kTrousers(70, 60, 55);
const cv::Scalar kHair(30, 40, 55);

cv::Scalar bgr_from_hsv(double h, double s, double v) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(h, s, v)), out;
  cv::cvtColor(px, out, cv::COLOR_HSV2BGR);
  const auto c = out.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

double band_hue(const cv::Scalar& bgr) {
  cv::Mat px(1, 1, CV_8UC3, bgr), out;
  cv::cvtColor(px, out, cv::COLOR_BGR2HSV);
  return out.at<cv::Vec3b>(0, 0)[0];
}

}  // namespace

SceneRenderer::SceneRenderer(est::CameraModel camera, est::Subject subject, SceneOptions options)
    : camera_(std::move(camera)), subject_(std::move(subject)), options_(options) {
  if (camera_.image_width <= 0 || camera_.image_height <= 0) {
    throw VisionError("scene: expected a camera with a positive image size, got " +
                      std::to_string(camera_.image_width) + "x" + std::to_string(camera_.image_height));
  }
  distractor_px_ = cv::Point2d(camera_.image_width * 0.2, camera_.image_height * 0.75);
  build_background();
}

void SceneRenderer::set_distractor_px(const cv::Point2d& p_px) { distractor_px_ = p_px; }

void SceneRenderer::build_background() {
  const int ss = options_.supersample;
  const int W = camera_.image_width * ss, H = camera_.image_height * ss;
  std::mt19937_64 rng(options_.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  background_.create(H, W, CV_8UC3);
  // A wall with a soft vertical gradient and a floor.
  for (int y = 0; y < H; ++y) {
    const double g = 0.85 + 0.15 * y / H;
    const cv::Scalar wall = y < H * 0.82 ? cv::Scalar(165, 178, 188) * g : cv::Scalar(90, 105, 125);
    background_.row(y).setTo(wall);
  }
  // Clutter: shelves, posters, books, plants, in any hue but the band's (the distractor is the one
  // deliberate exception).
  const double hb = band_hue(options_.band_bgr);
  for (int i = 0; i < options_.clutter_objects; ++i) {
    double h = U(rng) * 180.0;
    while (std::abs(h - hb) < 22.0 || std::abs(h - hb) > 158.0) h = U(rng) * 180.0;
    const cv::Scalar colour = bgr_from_hsv(h, 30 + U(rng) * 190, 60 + U(rng) * 170);
    const cv::Point c(static_cast<int>(U(rng) * W), static_cast<int>(U(rng) * H));
    const cv::Size half(static_cast<int>((8 + U(rng) * 55) * ss), static_cast<int>((8 + U(rng) * 55) * ss));
    if (U(rng) < 0.6) {
      cv::rectangle(background_, cv::Rect(c - cv::Point(half.width, half.height), half * 2), colour,
                    cv::FILLED);
    } else {
      cv::ellipse(background_, c, half, U(rng) * 180.0, 0, 360, colour, cv::FILLED);
    }
    if (U(rng) < 0.3) {  // some texture: stripes
      for (int k = -half.width; k < half.width; k += 6 * ss)
        cv::line(background_, c + cv::Point(k, -half.height), c + cv::Point(k, half.height), colour * 0.7,
                 ss);
    }
  }
  vignette_.create(camera_.image_height, camera_.image_width, CV_32FC3);
  const double cx = camera_.image_width / 2.0, cy = camera_.image_height / 2.0;
  const double r2max = cx * cx + cy * cy;
  for (int y = 0; y < vignette_.rows; ++y)
    for (int x = 0; x < vignette_.cols; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / r2max;
      const float g = options_.vignetting ? static_cast<float>(1.0 - 0.25 * r2) : 1.f;
      vignette_.at<cv::Vec3f>(y, x) = cv::Vec3f(g, g, g);
    }
}

void SceneRenderer::draw_body(cv::Mat& canvas, cv::Mat& labels, const ScenePose& pose) const {
  const int ss = options_.supersample;
  const Eigen::Vector3d c_W = -camera_.R_cw.transpose() * camera_.t_cw;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Painter painter{camera_, ss,  canvas,
                        labels,  c_W, ((c_W - pose.p_shoulder_W).normalized() + up).normalized()};
  // The body, back to front (painter's algorithm on primitive centres).
  const Eigen::Vector3d& S = pose.p_shoulder_W;
  const Eigen::Vector3d& E = pose.p_elbow_W;
  const Eigen::Vector3d& W = pose.p_wrist_W;
  Eigen::Vector3d fwd = subject_.forward_W - subject_.forward_W.dot(up) * up;
  fwd = fwd.norm() > 1e-6 ? fwd.normalized() : Eigen::Vector3d::UnitY();
  const double side = subject_.side == est::Side::kRight ? 1.0 : -1.0;
  const Eigen::Vector3d right = fwd.cross(up) * side;  // from the trunk towards the tracked arm
  const Eigen::Vector3d torso_c = S - 0.18 * right - 0.28 * up;
  Eigen::Matrix3d torso_axes;
  torso_axes << 0.17 * right, 0.10 * fwd, 0.30 * up;
  Eigen::Matrix3d legs_axes;
  legs_axes << 0.15 * right, 0.09 * fwd, 0.32 * up;
  const Eigen::Vector3d a = (W - E).normalized();
  const double bw = options_.band_width_m, br = options_.band_radius_m;
  const Eigen::Vector3d other_S = S - 0.36 * right;
  std::vector<Primitive> prims = {
      {(c_W - torso_c).norm(), [&](const Painter& p) { p.box(torso_c, torso_axes, kShirt, kLabelOther); }},
      {(c_W - (torso_c - 0.62 * up)).norm(),
       [&](const Painter& p) { p.box(torso_c - 0.62 * up, legs_axes, kTrousers, kLabelOther); }},
      {(c_W - (torso_c + 0.45 * up)).norm(),
       [&](const Painter& p) {
         p.cylinder(torso_c + 0.28 * up, torso_c + 0.4 * up, 0.05, 0.05, kSkin, kLabelOther, 0.5, false);
         p.sphere(torso_c + 0.5 * up + 0.01 * fwd, 0.105, kSkin, kLabelOther);
         p.sphere(torso_c + 0.53 * up - 0.03 * fwd, 0.1, kHair, kLabelOther);
       }},
      {(c_W - (other_S - 0.3 * up)).norm(),
       [&](const Painter& p) {
         p.cylinder(other_S, other_S - 0.3 * up, 0.048, 0.044, kShirt, kLabelOther, 0.5, false);
         p.cylinder(other_S - 0.3 * up, other_S - 0.58 * up, 0.035, 0.03, kSkin, kLabelOther, 0.5, true);
       }},
      {(c_W - 0.5 * (S + E)).norm(),
       [&](const Painter& p) {
         p.sphere(S, 0.052, kShirt, kLabelOther);
         p.cylinder(S, E, 0.05, 0.045, kShirt, kLabelOther, 0.5, false);
         p.sphere(E, 0.045, kShirt, kLabelOther);
       }},
      {(c_W - 0.5 * (E + W)).norm(),
       [&](const Painter& p) {
         p.cylinder(E, W - (bw / 2 + 0.006) * a, 0.044, 0.041, kShirt, kLabelOther, 0.5, true);
       }},
      // The wrist and its band as one primitive: the skin inside, the band's front surface over it.
      {(c_W - W).norm(),
       [&](const Painter& p) {
         p.cylinder(W - (bw / 2 + 0.01) * a, W + (bw / 2 + 0.006) * a, 0.8 * br, 0.7 * br, kSkin, kLabelOther,
                    0.5, false);
         p.cylinder(W - bw / 2 * a, W + bw / 2 * a, br, br, options_.band_bgr, kLabelBand, 0.6, false);
       }},
      {(c_W - (W + (bw / 2 + 0.05) * a)).norm(),
       [&](const Painter& p) {
         // The hand begins past the wrist crease, narrow at the wrist: it hides the band only when
         // the forearm points at the camera.
         p.cylinder(W + (bw / 2 + 0.004) * a, W + (bw / 2 + 0.03) * a, 0.7 * br, 0.8 * br, kSkin, kLabelOther,
                    0.5, false);
         p.cylinder(W + (bw / 2 + 0.03) * a, W + (bw / 2 + 0.1) * a, 0.026, 0.032, kSkin, kLabelOther, 0.5,
                    true);
       }},
  };
  std::stable_sort(prims.begin(), prims.end(),
                   [](const Primitive& l, const Primitive& r) { return l.depth_m > r.depth_m; });
  for (const auto& prim : prims) prim.draw(painter);
}

cv::Mat SceneRenderer::body_mask(const std::vector<ScenePose>& poses) const {
  cv::Mat canvas = cv::Mat::zeros(background_.size(), CV_8UC3);
  cv::Mat labels = cv::Mat::zeros(background_.size(), CV_8U), mask;
  for (const auto& pose : poses) draw_body(canvas, labels, pose);
  cv::resize(labels > 0, mask, cv::Size(camera_.image_width, camera_.image_height), 0, 0, cv::INTER_AREA);
  return mask > 0;
}

RenderedFrame SceneRenderer::render(const ScenePose& pose, double drift, bool occluded, int frame) const {
  const int ss = options_.supersample;
  cv::Mat canvas = background_.clone();
  cv::Mat labels = cv::Mat::zeros(canvas.size(), CV_8U);
  auto hi = [&](const cv::Point2d& p) {
    return cv::Point(cvRound(p.x * ss + (ss - 1) / 2.0), cvRound(p.y * ss + (ss - 1) / 2.0));
  };
  if (options_.distractor) {
    const double h = band_hue(options_.band_bgr) + options_.distractor_hue_offset;
    const cv::Scalar colour = bgr_from_hsv(h, 215, 200);
    cv::ellipse(canvas, hi(distractor_px_), cv::Size(15 * ss, 10 * ss), 20.0, 0, 360, colour, cv::FILLED);
    cv::ellipse(canvas, hi(distractor_px_) + cv::Point(0, 3 * ss), cv::Size(11 * ss, 5 * ss), 20.0, 0, 360,
                colour * 0.8, cv::FILLED);
  }
  draw_lookalikes(canvas, labels, SceneLookalike::Shape::kCushion, frame);  // on the wall, behind the body
  draw_body(canvas, labels, pose);
  draw_lookalikes(canvas, labels, SceneLookalike::Shape::kGlove, frame);  // the other hand, in front

  RenderedFrame out;
  const Eigen::Vector3d& W = pose.p_wrist_W;
  const double br = options_.band_radius_m;
  out.occluded = occluded;
  out.wrist_px = project_world(camera_, {cvp(W)})[0];
  if (occluded) {
    // Something passes in front of the wrist: the other hand, a cup. Big enough to hide the band.
    std::mt19937 rng(static_cast<unsigned>(frame / 30 + 17));
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const double depth = (camera_.R_cw * W + camera_.t_cw).z();
    const double r_band = camera_.K(0, 0) * br / std::max(depth, 0.1);
    const cv::Size axes(cvRound(std::max(3.4 * r_band, 30.0) * ss),
                        cvRound(std::max(2.8 * r_band, 26.0) * ss));
    const cv::Point c = hi(out.wrist_px + cv::Point2d(U(rng) * 0.6 * r_band, U(rng) * 0.6 * r_band));
    const double angle = 90.0 * U(rng);
    cv::ellipse(canvas, c, axes, angle, 0, 360, cv::Scalar(62, 88, 120), cv::FILLED);
    cv::ellipse(canvas, c + cv::Point(axes.width / 5, axes.height / 4), axes / 2, angle, 0, 360,
                cv::Scalar(50, 72, 100), cv::FILLED);
    cv::ellipse(labels, c, axes, angle, 0, 360, cv::Scalar(kLabelOther), cv::FILLED);
  }

  // Ground truth of what is visible of the band and of the look-alikes.
  out.lookalike_boxes_px = visible_lookalikes(labels, frame);
  const cv::Mat band = labels == kLabelBand;
  const cv::Moments m = cv::moments(band, true);
  out.band_pixels = m.m00 / (ss * ss);
  cv::resize(band, out.band_mask, cv::Size(camera_.image_width, camera_.image_height), 0, 0, cv::INTER_AREA);
  cv::threshold(out.band_mask, out.band_mask, 127, 255, cv::THRESH_BINARY);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.band_centroid_px = out.band_inner_px = cv::Point2d(nan, nan);
  if (m.m00 > 0) {
    out.band_centroid_px =
        cv::Point2d((m.m10 / m.m00 - (ss - 1) / 2.0) / ss, (m.m01 / m.m00 - (ss - 1) / 2.0) / ss);
    const cv::Rect r = cv::boundingRect(band);
    cv::Mat crop, dist;
    cv::copyMakeBorder(band(r), crop, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::distanceTransform(crop, dist, cv::DIST_L2, 3);
    cv::Point best;
    cv::minMaxLoc(dist, nullptr, nullptr, nullptr, &best);
    out.band_inner_px =
        cv::Point2d((best.x - 1 + r.x - (ss - 1) / 2.0) / ss, (best.y - 1 + r.y - (ss - 1) / 2.0) / ss);
  }

  // Camera: downsample (the supersampling is the anti-aliasing), lighting drift, vignetting, noise.
  cv::Mat small, f;
  cv::resize(canvas, small, cv::Size(camera_.image_width, camera_.image_height), 0, 0, cv::INTER_AREA);
  small.convertTo(f, CV_32FC3);
  const double s = std::clamp(drift, 0.0, 1.0);
  const double b = 1.0 + options_.brightness_drift * s;
  const cv::Scalar gains(b * (1.0 - options_.warmth_drift * s), b, b * (1.0 + options_.warmth_drift * s));
  cv::multiply(f, vignette_, f);
  cv::multiply(f, gains, f);
  if (options_.noise_sigma > 0) {
    cv::Mat noise(f.size(), CV_32FC3);
    cv::theRNG().state = options_.seed * 7919u + static_cast<std::uint64_t>(frame);
    cv::randn(noise, 0.0, options_.noise_sigma);
    f += noise;
  }
  f.convertTo(out.bgr, CV_8UC3);
  if (options_.jpeg_quality > 0) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", out.bgr, buf, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality});
    out.bgr = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
  return out;
}

cv::Point2d place_distractor(const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                             double clearance_px, const cv::Mat& avoid, int avoid_half_px) {
  const int half = avoid_half_px;
  cv::Point2d mean(0, 0);
  int n = 0;
  for (const auto& p : wrist_path_px)
    if (std::isfinite(p.x) && std::isfinite(p.y)) {
      mean += p;
      ++n;
    }
  if (n == 0) return {image.width * 0.2, image.height * 0.75};
  mean *= 1.0 / n;
  cv::Point2d best(image.width * 0.2, image.height * 0.75);
  double best_d = std::numeric_limits<double>::infinity();
  for (int y = 30; y < image.height - 30; y += 8) {
    for (int x = 30; x < image.width - 30; x += 8) {
      const cv::Point2d c(x, y);
      double clear = std::numeric_limits<double>::infinity();
      for (const auto& p : wrist_path_px)
        if (std::isfinite(p.x)) clear = std::min(clear, cv::norm(p - c));
      if (clear < clearance_px) continue;
      if (!avoid.empty() && cv::countNonZero(avoid(cv::Rect(x - half, y - half, 2 * half, 2 * half) &
                                                   cv::Rect(0, 0, avoid.cols, avoid.rows))) > 0)
        continue;
      const double d = cv::norm(c - mean) + 2.0 * (clear - clearance_px);
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
  }
  return best;
}

}  // namespace armtrack::vision
