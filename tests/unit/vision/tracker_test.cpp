#include <armtrack/vision/scene.hpp>
#include <armtrack/vision/synthetic.hpp>
#include <armtrack/vision/tracker.hpp>

#include <gtest/gtest.h>

#include <algorithm>

using namespace armtrack::vision;

namespace {

std::vector<RenderedFrame> render(const std::string& motion, int n, double drift_end, int occluded_from,
                                  int occluded_to, std::uint64_t seed = 3) {
  const auto cam = reference_webcam();
  const auto sub = reference_subject();
  SceneOptions o;
  o.seed = seed;
  o.jpeg_quality = 90;
  SceneRenderer scene(cam, sub, o);
  std::vector<RenderedFrame> frames;
  for (int k = 0; k < n; ++k) {
    const bool occ = k >= occluded_from && k < occluded_to;
    frames.push_back(
        scene.render(arm_pose(sub, motion, k / 25.0), drift_end * k / std::max(n - 1, 1), occ, k));
  }
  return frames;
}

ColourModel model_of(const std::vector<RenderedFrame>& frames) {
  ColourModelBuilder b;
  for (int k = 0; k < 3; ++k) b.add(frames[k * 2].bgr, {frames[k * 2].band_inner_px}, k * 2);
  return b.build();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[v.size() / 2];
}

}  // namespace

TEST(Tracker, tracks_a_rendered_moving_band_within_tolerance) {
  const auto frames = render("fast", 40, 0.0, -1, -1);
  Tracker tracker(model_of(frames));
  std::vector<double> err;
  for (const auto& f : frames) {
    const auto d = tracker.track(f.bgr);
    ASSERT_TRUE(d.found);
    err.push_back(cv::norm(d.centroid_px - f.wrist_px));
  }
  // The band moves ~25 px per frame here; the centroid stays within a few pixels of the wrist (the
  // benchmark reports the exact figures).
  EXPECT_LT(median(err), 4.0);
  EXPECT_LT(*std::max_element(err.begin(), err.end()), 8.0);
}

TEST(Tracker, reports_no_detection_on_a_frame_without_the_band) {
  const auto frames = render("circle", 20, 0.0, 10, 20);
  Tracker tracker(model_of(frames));
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(tracker.track(frames[k].bgr).found) << k;
  for (int k = 10; k < 20; ++k) {
    ASSERT_EQ(frames[k].band_pixels, 0.0);
    EXPECT_FALSE(tracker.track(frames[k].bgr).found) << "frame " << k << " has no band in view";
  }
  EXPECT_EQ(tracker.lost_frames(), 10u);
}

TEST(Tracker, reacquires_after_an_occlusion) {
  const auto frames = render("circle", 36, 0.0, 10, 25);
  Tracker tracker(model_of(frames));
  for (int k = 0; k < 25; ++k) (void)tracker.track(frames[k].bgr);
  int first = -1;
  for (int k = 25; k < 36 && first < 0; ++k)
    if (tracker.track(frames[k].bgr).found) first = k - 25;
  ASSERT_GE(first, 0);
  EXPECT_LE(first, 3);
}

TEST(Tracker, a_look_alike_beside_the_hidden_band_is_no_detection_not_a_jump_onto_it) {
  // The band hidden for 10 frames with an object 20 degrees of hue away from it 55 px beside it,
  // inside the whole-frame search's radius: the tracker must say "no detection", not lock onto the
  // object (with min_reacquire_backprojection 0, the old behaviour, it locked onto it).
  const auto cam = reference_webcam();
  const auto sub = reference_subject();
  SceneOptions o;
  o.seed = 5;
  o.jpeg_quality = 90;
  o.distractor_hue_offset = 10.0;
  SceneRenderer scene(cam, sub, o);
  const cv::Point2d at_hiding = scene.render(arm_pose(sub, "circle", 10 / 25.0), 0.0, true, 10).wrist_px;
  const cv::Point2d look_alike = at_hiding + cv::Point2d(-55.0, 0.0);
  scene.set_distractor_px(look_alike);
  std::vector<RenderedFrame> frames;
  for (int k = 0; k < 20; ++k)
    frames.push_back(scene.render(arm_pose(sub, "circle", k / 25.0), 0.0, k >= 10, k));
  Tracker tracker(model_of(frames));
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(tracker.track(frames[k].bgr).found) << k;
  for (int k = 10; k < 20; ++k) {
    const auto d = tracker.track(frames[k].bgr);
    EXPECT_FALSE(d.found) << "frame " << k << ": band hidden, yet a detection at (" << d.centroid_px.x << ", "
                          << d.centroid_px.y << "); the look-alike is at (" << look_alike.x << ", "
                          << look_alike.y << ")";
  }
}

TEST(Tracker, holds_through_lighting_drift_of_a_third) {
  // Brightness -1/3 and colour temperature +1/3 over 45 frames: far faster than a real session.
  const auto frames = render("circle", 45, 1.0, -1, -1, 5);
  Tracker tracker(model_of(frames));
  std::vector<double> err;
  int found = 0;
  for (const auto& f : frames) {
    const auto d = tracker.track(f.bgr);
    if (!d.found) continue;
    ++found;
    err.push_back(cv::norm(d.centroid_px - f.wrist_px));
  }
  EXPECT_EQ(found, 45);
  EXPECT_LT(median(err), 4.0);
  // The end of the drift: the band's colour has moved, yet the last frames are tracked.
  EXPECT_LT(err.back(), 8.0);
}

TEST(Tracker, centroid_is_the_band_axis_centre_not_the_visible_half) {
  // The band's visible half is a crescent whose pixel mean sits ~4 px off the wrist at 2 m; the
  // reported centre must be the wrist on the band's axis, without a constant offset, through the
  // lighting drift.
  const auto frames = render("reach", 60, 1.0, -1, -1, 7);
  Tracker tracker(model_of(frames));
  std::vector<double> err;
  cv::Point2d bias(0, 0), visible_bias(0, 0);
  for (const auto& f : frames) {
    const auto d = tracker.track(f.bgr);
    ASSERT_TRUE(d.found);
    err.push_back(cv::norm(d.centroid_px - f.wrist_px));
    bias += (d.centroid_px - f.wrist_px) / static_cast<double>(frames.size());
    visible_bias += (f.band_centroid_px - f.wrist_px) / static_cast<double>(frames.size());
  }
  EXPECT_GT(cv::norm(visible_bias), 2.5);  // the scene does put the visible centroid off the wrist
  EXPECT_LT(cv::norm(bias), 1.0);
  EXPECT_LT(median(err), 1.5);
}
