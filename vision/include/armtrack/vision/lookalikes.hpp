#pragma once
// Other objects of the band's colour in view (issue 17): a cushion on the wall, the other hand in a
// glove of that colour. The tracker finds them in its whole-frame searches (the regions of the frame
// that match the colour model as well as the band does), follows each from search to search, and
// never takes one of them for the band; the user is told in plain words where they are.
#include <opencv2/core.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace armtrack::vision {

/// A region of a frame that matches the colour model: a connected blob of the thresholded back
/// projection.
struct ColourRegion {
  cv::Rect box_px;          ///< bounding box, raw image
  cv::Point2d centroid_px;  ///< raw image
  double area_px = 0.0;     ///< pixels (at full resolution)
  double mean_bp = 0.0;     ///< mean back projection over the blob, 0..255
};

/// The regions of `bp` (a back projection at 1/`factor` of the image's resolution, CV_8U) above
/// `threshold` with at least `min_area_px` pixels and a mean back projection of at least
/// `min_mean_bp`, largest first. Coordinates and areas are at full resolution.
std::vector<ColourRegion> colour_regions(const cv::Mat& bp, int factor, int threshold, double min_area_px,
                                         double min_mean_bp);

struct LookalikeOptions {
  double max_speed_px_s = 1250.0;  ///< how fast one may move (a hand: the wrist's 3 m/s), px/s
  double accel_px_s2 = 3000.0;     ///< how fast it may change speed (10 m/s^2 at 2 m), px/s^2: the
                                   ///< position margin of a prediction dt old is accel dt^2 / 2
  double margin_px = 6.0;          ///< position margin of a fresh prediction, px
  double max_area_ratio = 1.6;     ///< a region explained by a look-alike has its area within this
  double forget_s = 2.0;           ///< a look-alike not seen for this long is forgotten, s
  double min_area_px = 40.0;       ///< smaller regions are not followed (JPEG specks), px
};

/// The look-alikes the tracker knows, each followed (position, velocity, area) from one whole-frame
/// search to the next.
class LookalikeTracks {
 public:
  explicit LookalikeTracks(LookalikeOptions options = {}) : options_(options) {}

  /// The regions of a search at t_s that are not the band: each continues the look-alike that
  /// explains it, or starts a new one. Look-alikes not seen for forget_s are dropped.
  void update(const std::vector<ColourRegion>& regions, double t_s);
  /// True when `r` at t_s is where a known look-alike is predicted and of its size.
  bool explains(const ColourRegion& r, double t_s) const;
  /// The look-alikes the last update saw, largest first.
  std::vector<ColourRegion> in_view() const;
  bool any_in_view() const;
  void clear() { tracks_.clear(); }
  const LookalikeOptions& options() const { return options_; }
  void set_max_speed_px_s(double px_s) { options_.max_speed_px_s = px_s; }

 private:
  struct Track {
    ColourRegion region;
    cv::Point2d velocity_px_s{0, 0};
    double t_seen_s = 0.0;
    bool seen_last = false;  // in the last update
  };
  int best_match(const ColourRegion& r, double t_s) const;  // index into tracks_, -1 = none
  LookalikeOptions options_;
  std::vector<Track> tracks_;
};

/// The plain-words warning for the user, empty when `lookalikes` is: "another object of the band's
/// colour is in view at (570, 64), 60×50 px: move it out of view, or use a band of another colour"
/// (the largest one's centre and size; "3 other objects ... the largest at ..." for several).
std::string lookalike_warning(const std::vector<ColourRegion>& lookalikes);

/// When to tell the user: the first time look-alikes are in view, and whenever their number changes
/// (a moving one is not news at every frame).
class LookalikeNotice {
 public:
  /// The message to give for what is in view now, or "" when nothing changed since the last one.
  std::string update(const std::vector<ColourRegion>& in_view);

 private:
  std::size_t told_ = 0;
};

/// A shorter form for NodeHealth.status (ASCII, about 100 characters): "1 object of the band's colour
/// in view at (570, 64), 60x50 px: move it away or change the band".
std::string lookalike_status(const std::vector<ColourRegion>& lookalikes);

}  // namespace armtrack::vision
