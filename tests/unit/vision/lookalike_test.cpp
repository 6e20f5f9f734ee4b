// Issue 17: the tracker follows the band the user marked, never another object of its colour.
#include <armtrack/vision/camera_cv.hpp>
#include <armtrack/vision/colour_model.hpp>
#include <armtrack/vision/lookalikes.hpp>
#include <armtrack/vision/offline.hpp>
#include <armtrack/vision/scene.hpp>
#include <armtrack/vision/synthetic.hpp>
#include <armtrack/vision/tracker.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <gtest/gtest.h>

#include <filesystem>

using namespace armtrack;
using namespace armtrack::vision;

namespace {

struct Clip {
  std::vector<RenderedFrame> frames;
  ColourModel model;
  std::vector<cv::Point2d> samples;  // on the band in its first visible frame, as a user clicks them
};

// `n` frames of a circle at 25 Hz with the look-alikes `l` (placed relative to the wrist by `place`),
// the band hidden in [hidden_from, hidden_to).
Clip render(int n, const std::function<std::vector<SceneLookalike>(const std::vector<cv::Point2d>&)>& place,
            int hidden_from = -1, int hidden_to = -1) {
  const auto cam = reference_webcam();
  const auto sub = reference_subject();
  SceneOptions o;
  o.seed = 9;
  o.jpeg_quality = 90;
  o.distractor = false;
  SceneRenderer scene(cam, sub, o);
  std::vector<cv::Point2d> path;
  for (int k = 0; k < n; ++k) {
    const auto w = arm_pose(sub, "circle", k / 25.0).p_wrist_W;
    path.push_back(project_world(cam, {cv::Point3d(w.x(), w.y(), w.z())})[0]);
  }
  scene.set_lookalikes(place(path));
  Clip c;
  for (int k = 0; k < n; ++k)
    c.frames.push_back(
        scene.render(arm_pose(sub, "circle", k / 25.0), 0.0, k >= hidden_from && k < hidden_to, k));
  // The samples: on the band in the first frame that shows it.
  std::size_t first = 0;
  while (first + 1 < c.frames.size() && c.frames[first].band_pixels < 40) ++first;
  ColourModelBuilder b;
  b.add(c.frames[first].bgr, {c.frames[first].band_inner_px}, static_cast<int>(first));
  c.model = b.build();
  c.samples = {c.frames[first].band_inner_px};
  return c;
}

// A cushion of the band's colour, 3x its area, `dx` px beside the wrist's first position.
std::vector<SceneLookalike> cushion_beside(const std::vector<cv::Point2d>& path, double dx) {
  SceneLookalike l;
  l.centre_px = path.front() + cv::Point2d(dx, -10.0);
  l.size_px = {34.0, 28.0};
  return {l};
}

bool inside(const cv::Point2d& p, const std::vector<cv::Rect>& boxes) {
  for (const auto& b : boxes)
    if ((b + cv::Size(6, 6) - cv::Point(3, 3)).contains(cv::Point(cvRound(p.x), cvRound(p.y)))) return true;
  return false;
}

// The tight gate of a prior exactly at the wrist of `frame`: what the fusion would predict.
ImageGate gate_at(const cv::Point2d& p_px) {
  ImageGate g;
  g.centre_px = p_px;
  g.cov_px2 = cv::Matx22d(36.0, 0.0, 0.0, 36.0);  // 6 px sigma
  return g;
}

}  // namespace

TEST(Lookalikes, starts_at_the_samples_with_a_bigger_lookalike_in_frame_0) {
  // The failure: a cushion of the band's exact colour, larger than the band, in view from
  // frame 0. From the samples, every frame is the band; the cushion is named; a tracker given no
  // start refuses to guess between the two instead of taking the stronger blob.
  const Clip c = render(30, [](const auto& path) { return cushion_beside(path, -75.0); });
  ASSERT_EQ(c.frames[0].lookalike_boxes_px.size(), 1u);
  {
    Tracker blind(c.model);
    const auto d = blind.track(c.frames[0].bgr, {0.0, nullptr});
    EXPECT_FALSE(d.found) << "took (" << d.centroid_px.x << ", " << d.centroid_px.y << ") without a start";
    EXPECT_EQ(d.miss, Miss::kAmbiguous);
    EXPECT_EQ(d.candidates.size(), 2u);
  }
  Tracker tracker(c.model);
  tracker.start_at(c.samples, 0.0);
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const auto& f = c.frames[k];
    const auto d = tracker.track(f.bgr, {static_cast<double>(k) / 25.0, nullptr});
    ASSERT_TRUE(d.found) << "frame " << k;
    EXPECT_LT(cv::norm(d.centroid_px - f.wrist_px), 4.0) << "frame " << k;
    EXPECT_FALSE(inside(d.centroid_px, f.lookalike_boxes_px)) << "frame " << k << ": on the cushion";
  }
  const auto seen = tracker.lookalikes();
  ASSERT_EQ(seen.size(), 1u);
  const cv::Rect truth = c.frames.back().lookalike_boxes_px.front();
  const cv::Point2d centre(truth.x + truth.width / 2.0, truth.y + truth.height / 2.0);
  EXPECT_LT(cv::norm(seen.front().centroid_px - centre), 4.0);
}

TEST(Lookalikes, without_a_start_the_cushion_alone_while_the_band_hides_is_not_taken) {
  // A tracker with no start (a model saved without the band's region, no fusion yet) refuses between
  // the band and the cushion; then the band hides (frames 6-14) and the cushion is the only region of
  // the band's colour in view: still not the band. With the fusion's gate on the band it starts.
  const Clip c = render(
      20, [](const auto& path) { return cushion_beside(path, -75.0); }, 6, 15);
  Tracker blind(c.model);
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const auto d = blind.track(c.frames[k].bgr, {static_cast<double>(k) / 25.0, nullptr});
    EXPECT_FALSE(d.found) << "frame " << k << ": took (" << d.centroid_px.x << ", " << d.centroid_px.y << ")";
    EXPECT_EQ(d.miss, Miss::kAmbiguous) << "frame " << k;
    if (k >= 6 && k < 15) {
      ASSERT_EQ(d.candidates.size(), 1u) << "frame " << k;
      EXPECT_NE(refusal_message(d).find("another was in view beside it before"), std::string::npos)
          << refusal_message(d);
    }
  }
  Tracker gated(c.model);
  const auto& f = c.frames.back();
  const auto g = gate_at(f.wrist_px);
  const auto d = gated.track(f.bgr, {0.0, &g});
  ASSERT_TRUE(d.found);
  EXPECT_LT(cv::norm(d.centroid_px - f.wrist_px), 4.0);
}

TEST(Lookalikes, a_glove_that_appears_later_is_named_and_never_taken_for_the_band) {
  // The other hand in a glove of the band's colour comes into view at frame 12 and moves past the
  // band 50 px from it, while the band is hidden for frames 20-27 (the worst moment).
  const int n = 40;
  const Clip c = render(
      n,
      [&](const auto& path) {
        SceneLookalike g;
        g.shape = SceneLookalike::Shape::kGlove;
        g.size_px = {30.0, 34.0};
        g.first_frame = 12;
        g.velocity_px_per_frame = {6.0, 0.0};
        g.centre_px = path[24] + cv::Point2d(-6.0 * 12, 50.0);
        return std::vector<SceneLookalike>{g};
      },
      20, 28);
  Tracker tracker(c.model);
  tracker.start_at(c.samples, 0.0);
  int named_at = -1;
  for (int k = 0; k < n; ++k) {
    const auto& f = c.frames[static_cast<std::size_t>(k)];
    const auto d = tracker.track(f.bgr, {k / 25.0, nullptr});
    if (named_at < 0 && !tracker.lookalikes().empty()) named_at = k;
    if (f.occluded) {
      EXPECT_FALSE(d.found) << "frame " << k << ": band hidden, yet a detection at (" << d.centroid_px.x
                            << ", " << d.centroid_px.y << ")";
      continue;
    }
    EXPECT_FALSE(d.found && inside(d.centroid_px, f.lookalike_boxes_px)) << "frame " << k << ": on the glove";
    if (k < 20 || k >= 31) {
      EXPECT_TRUE(d.found) << "frame " << k;  // reacquired within 3 frames
    }
  }
  EXPECT_GE(named_at, 12);
  EXPECT_LE(named_at, 12 + TrackerOptions{}.lookalike_scan_idle);
}

TEST(Lookalikes, the_gate_rejects_a_lookalike_outside_it_and_accepts_the_band_inside) {
  // No band history (a vision node started without samples or a saved region): with the band hidden
  // only the cushion is in view, and without a gate it would be taken as the only candidate; the
  // fusion's gate at the wrist rejects it. With the band back, the gate picks it out of the two.
  const Clip c = render(
      3, [](const auto& path) { return cushion_beside(path, -80.0); }, 0, 1);
  const auto& hidden = c.frames[0];
  ASSERT_EQ(hidden.band_pixels, 0.0);
  ASSERT_EQ(hidden.lookalike_boxes_px.size(), 1u);
  {
    Tracker ungated(c.model);
    const auto d = ungated.track(hidden.bgr, {0.0, nullptr});
    EXPECT_TRUE(d.found) << "the cushion alone is not a candidate";
  }
  Tracker tracker(c.model);
  const ImageGate at_wrist = gate_at(hidden.wrist_px);
  const cv::Rect cushion = hidden.lookalike_boxes_px.front();
  ASSERT_FALSE(
      at_wrist.contains(cv::Point2d(cushion.x + cushion.width / 2.0, cushion.y + cushion.height / 2.0)));
  const auto d0 = tracker.track(hidden.bgr, {0.0, &at_wrist});
  EXPECT_FALSE(d0.found) << "took the cushion at (" << d0.centroid_px.x << ", " << d0.centroid_px.y << ")";
  EXPECT_EQ(d0.miss, Miss::kOutsideGate);
  const auto& back = c.frames[1];
  const ImageGate gate = gate_at(back.wrist_px);
  const auto d1 = tracker.track(back.bgr, {0.04, &gate});
  ASSERT_TRUE(d1.found);
  EXPECT_LT(cv::norm(d1.centroid_px - back.wrist_px), 4.0);
  EXPECT_EQ(tracker.lookalikes().size(), 1u);
}

TEST(Lookalikes, the_warning_names_the_lookalike_position_and_size) {
  ColourRegion big{{540, 39, 60, 50}, {570.0, 64.0}, 2400.0, 200.0};
  ColourRegion small{{100, 300, 20, 20}, {110.0, 310.0}, 300.0, 180.0};
  EXPECT_EQ(
      lookalike_warning({big}),
      "another object of the band's colour is in view at (570, 64), 60\u00d750 px: move it out of view, "
      "or use a band of another colour");
  const std::string two = lookalike_warning({big, small});
  EXPECT_NE(two.find("2 other objects"), std::string::npos) << two;
  EXPECT_NE(two.find("the largest at (570, 64), 60\u00d750 px"), std::string::npos) << two;
  EXPECT_EQ(lookalike_warning({}), "");
  const std::string status = lookalike_status({big, small});
  EXPECT_NE(status.find("(570, 64), 60x50 px"), std::string::npos) << status;
  EXPECT_LT(status.size(), 128u);  // NodeHealth.status is string<128>
  // Said when it changes, not at every frame.
  LookalikeNotice notice;
  EXPECT_NE(notice.update({big}), "");
  EXPECT_EQ(notice.update({big}), "");
  EXPECT_NE(notice.update({big, small}).find("2 other"), std::string::npos);
  EXPECT_NE(notice.update({}).find("out of view"), std::string::npos);
}

TEST(Lookalikes, a_lookalike_out_of_sight_does_not_explain_a_region_far_from_it) {
  // A glove's fragment seen at the image's edge, then gone: half a second later it must not
  // "explain" a band-sized region 350 px away (the band itself), however fast hands can move.
  LookalikeTracks tracks;
  tracks.update({{{620, 298, 15, 40}, {635.0, 318.0}, 264.0, 190.0}}, 0.0);
  const ColourRegion band{{276, 305, 16, 16}, {284.0, 313.0}, 252.0, 205.0};
  EXPECT_FALSE(tracks.explains(band, 0.5));
  // One followed at constant velocity is found where its velocity takes it.
  LookalikeTracks moving;
  for (int k = 0; k < 3; ++k)
    moving.update({{{100 + 8 * k, 300, 36, 40}, {118.0 + 8 * k, 320.0}, 800.0, 210.0}}, k * 0.04);
  EXPECT_TRUE(moving.explains({{140, 300, 36, 40}, {158.0, 320.0}, 790.0, 210.0}, 0.2));
  EXPECT_FALSE(moving.explains({{140, 300, 12, 12}, {158.0, 320.0}, 200.0, 210.0}, 0.2)) << "not its size";
}

TEST(WristGate, projects_the_predicted_wrist_with_its_covariance) {
  const auto cam = reference_webcam();
  const auto sub = reference_subject();
  const auto pose = arm_pose(sub, "circle", 0.0);
  WristPrior p;
  p.t_s = 1.0;
  p.p_wrist_W = pose.p_wrist_W;
  p.v_wrist_W = Eigen::Vector3d(0.5, 0.0, 0.0);
  p.cov_wrist_W = Eigen::Matrix3d::Identity() * 0.02 * 0.02;
  const cv::Point3d w(pose.p_wrist_W.x(), pose.p_wrist_W.y(), pose.p_wrist_W.z());
  const auto now = project_gate(cam, p, 1.0);
  ASSERT_TRUE(now);
  EXPECT_LT(cv::norm(now->centre_px - project_world(cam, {w})[0]), 1e-6);
  // 2 cm at 1.66 m with f = 600: about 7 px sigma, plus the centroid's 3 px.
  EXPECT_NEAR(std::sqrt(now->cov_px2(0, 0)), std::hypot(600.0 * 0.02 / 1.66, 3.0), 1.0);
  EXPECT_TRUE(now->trusted);
  // 40 ms later the wrist has moved 2 cm along +x (image -x: the camera faces the subject) and the
  // gate has grown.
  const auto later = project_gate(cam, p, 1.04);
  ASSERT_TRUE(later);
  EXPECT_LT(later->centre_px.x, now->centre_px.x - 5.0);
  EXPECT_GT(later->cov_px2(0, 0), now->cov_px2(0, 0));
  EXPECT_FALSE(project_gate(cam, p, 2.0)) << "a prior a second old makes no gate";
  p.ambiguous = true;
  const auto wide = project_gate(cam, p, 1.0);
  ASSERT_TRUE(wide);
  EXPECT_FALSE(wide->trusted);
  EXPECT_GT(wide->cov_px2(0, 0), 4.0 * now->cov_px2(0, 0));
  const auto e = wide->ellipse();
  EXPECT_NEAR(e.size.width, 2.0 * std::sqrt(wide->chi2 * std::max(wide->cov_px2(0, 0), wide->cov_px2(1, 1))),
              1.0);
}

TEST(WristGate, picks_the_prior_of_the_frame_and_bounds_the_band_speed) {
  std::vector<WristPrior> priors(3);
  priors[0].t_s = 0.0;
  priors[1].t_s = 0.01;
  priors[2].t_s = 0.02;
  EXPECT_EQ(prior_for(priors, 0.015, 0.5), &priors[1]);
  EXPECT_EQ(prior_for(priors, -0.1, 0.5), &priors[0]);
  EXPECT_EQ(prior_for(priors, 0.3, 0.5), &priors[2]);
  EXPECT_EQ(prior_for(priors, 3.0, 0.5), nullptr);
  // The reference webcam: the shoulder 2 m away, the arm 0.56 m long: 3 m/s at 1.44 m, f 600 px.
  EXPECT_NEAR(max_wrist_speed_px_s(reference_webcam(), reference_subject()), 3.0 * 600.0 / 1.44, 1.0);
}

TEST(ColourModel, keeps_the_band_region_and_reads_older_files_without_it) {
  const Clip c = render(1, [](const auto&) { return std::vector<SceneLookalike>{}; });
  ColourModel m = c.model;
  m.band_box_px = cv::Rect(250, 280, 18, 16);
  m.band_area_px = 210.5;
  const auto file = std::filesystem::temp_directory_path() / "armtrack_lookalike_model.yaml";
  save_colour_model(file, m);
  const auto back = load_colour_model(file);
  EXPECT_EQ(back.band_box_px, m.band_box_px);
  EXPECT_DOUBLE_EQ(back.band_area_px, 210.5);
  save_colour_model(file, c.model);  // no region: written as before
  EXPECT_EQ(load_colour_model(file).band_box_px.area(), 0);
  {
    cv::FileStorage fs(file.string(), cv::FileStorage::APPEND);
    fs << "band_box_px" << std::vector<int>{1, 2, -3, 4};
  }
  try {
    (void)load_colour_model(file);
    FAIL() << "a negative width was accepted";
  } catch (const VisionError& e) {
    EXPECT_NE(std::string(e.what()).find("band_box_px"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}
