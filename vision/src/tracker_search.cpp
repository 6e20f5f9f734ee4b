// The tracker's whole-frame search: which region of the band's colour is the band (tracker.hpp), and
// the look-alikes it follows meanwhile.
#include <armtrack/vision/tracker.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "rects.hpp"

namespace armtrack::vision {

void Tracker::start_at(const std::vector<cv::Point2d>& points_px, double t_s) {
  reset();
  if (points_px.empty()) return;
  cv::Point2d mean(0, 0);
  for (const auto& p : points_px) mean += p;
  anchor_ = Anchor::kSamples;
  anchor_px_ = mean / static_cast<double>(points_px.size());
  anchor_t_s_ = t_s;
}

void Tracker::start_near(const cv::Rect& box_px, double area_px) {
  reset();
  if (box_px.area() <= 0) return;
  anchor_ = Anchor::kRegion;
  anchor_box_px_ = box_px;
  anchor_px_ = cv::Point2d(box_px.x + box_px.width / 2.0, box_px.y + box_px.height / 2.0);
  if (area_px > 0.0) ref_area_px_ = area_px;
}

void Tracker::set_max_speed_px_s(double px_s) {
  options_.max_speed_px_s = px_s;
  options_.lookalikes.max_speed_px_s = px_s;
  lookalikes_.set_max_speed_px_s(px_s);
}

std::vector<ColourRegion> Tracker::search_whole_frame(const cv::Mat& bgr, int factor,
                                                      double min_area_px) const {
  // Halved step by step: OpenCV's area resampling is fast for a factor of 2 and five times slower
  // for 4 in one go (measured on the benchmark's frames).
  int f = 1;
  cv::Mat small = bgr;
  while (2 * f <= std::max(factor, 1)) {
    cv::resize(small, small, cv::Size(small.cols / 2, small.rows / 2), 0, 0, cv::INTER_AREA);
    f *= 2;
  }
  cv::Mat hsv, bp;
  back_project(small, hsv, bp);
  // Only regions that look like the band itself: a similar colour (a weaker back projection) is
  // neither a candidate nor a look-alike.
  return colour_regions(bp, f, options_.blob_threshold, min_area_px, options_.min_reacquire_backprojection);
}

void Tracker::scan_lookalikes(const cv::Mat& bgr, double t_s) {
  last_scan_frame_ = frames_;
  std::vector<ColourRegion> others;
  const cv::Rect band = detail::grow(window_, 2, bgr.size());
  // Look-alikes are at least the size a track needs: half the search's resolution does for them, and
  // costs a quarter (connected components on a cluttered room are most of a search's time).
  const int f = 2 * std::max(options_.search_downsample, 1);
  for (const auto& r : search_whole_frame(bgr, f, options_.lookalikes.min_area_px))
    if ((r.box_px & band).area() == 0) others.push_back(r);
  lookalikes_.update(others, t_s);
}

bool Tracker::within_reach(const ColourRegion& r, double t_s) const {
  if (anchor_ == Anchor::kNone) return true;
  if (anchor_ == Anchor::kRegion) {
    // A saved region has no time: the band is taken near it, not anywhere it could have gone.
    const cv::Rect near =
        detail::grow(anchor_box_px_, static_cast<int>(options_.start_radius_px), cv::Size(1 << 20, 1 << 20));
    return near.contains(cv::Point(cvRound(r.centroid_px.x), cvRound(r.centroid_px.y)));
  }
  const double reach = options_.max_speed_px_s * std::abs(t_s - anchor_t_s_) + options_.reach_margin_px;
  return cv::norm(r.centroid_px - anchor_px_) <= reach;
}

double Tracker::area_limit() const {
  // The band's area changes with the view; after a long loss the reference is stale, so the allowed
  // ratio widens with the frames lost.
  return options_.max_area_change * (1.0 + 0.05 * lost_streak_);
}

bool Tracker::area_fits(double area_px) const {
  if (ref_area_px_ <= 0.0) return true;
  const double ratio = area_px / ref_area_px_;
  return ratio <= area_limit() && ratio >= 1.0 / area_limit();
}

bool Tracker::certainly_not_band(const ColourRegion& r, double t_s) const {
  if (lookalikes_.explains(r, t_s) || r.area_px > options_.max_blob_area_px) return true;
  if (anchor_ != Anchor::kFix && anchor_ != Anchor::kSamples) return false;
  if (!within_reach(r, t_s)) return true;
  // Much bigger than the band was at its last fix: its area cannot grow that fast (a smaller region
  // may be the band coming out from behind something, and is not barred).
  return anchor_ == Anchor::kFix && ref_area_px_ > 0.0 && r.area_px > ref_area_px_ * area_limit();
}

int Tracker::choose(const std::vector<ColourRegion>& regions, double t_s, const ImageGate* gate,
                    BandDetection& out) {
  // Each region is a known look-alike or certainly not the band, outside the fusion's gate, of the
  // wrong size, or a candidate.
  std::vector<int> candidates;
  bool lookalike = false, outside_gate = false;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const ColourRegion& r = regions[i];
    if (certainly_not_band(r, t_s)) {
      lookalike = true;
    } else if (gate && !gate->contains(r.centroid_px)) {
      outside_gate = true;
    } else if (area_fits(r.area_px)) {
      candidates.push_back(static_cast<int>(i));
    }
  }
  const auto nearest = [&](const cv::Point2d& p, const std::vector<int>& among) {
    return *std::min_element(among.begin(), among.end(), [&](int a, int b) {
      return cv::norm(regions[static_cast<std::size_t>(a)].centroid_px - p) <
             cv::norm(regions[static_cast<std::size_t>(b)].centroid_px - p);
    });
  };
  if (candidates.empty()) {
    out.miss = outside_gate ? Miss::kOutsideGate : lookalike ? Miss::kOnlyLookalikes : Miss::kNotInView;
    return -1;
  }
  // From the last fix or the colour samples: the candidate nearest to where the band was.
  if (anchor_ == Anchor::kFix || anchor_ == Anchor::kSamples) return nearest(anchor_px_, candidates);
  if (anchor_ == Anchor::kRegion) {
    std::vector<int> near;
    for (const int i : candidates)
      if (within_reach(regions[static_cast<std::size_t>(i)], t_s)) near.push_back(i);
    if (!near.empty()) return nearest(anchor_px_, near);
  }
  // No band history: only a candidate that nothing else could be confused with. Inside the fusion's
  // (trusted) gate, the single one there; without it, the single region of the band's colour in view,
  // and only if there never were several: a cushion alone in view while the band is hidden is not
  // the band.
  const bool single =
      candidates.size() == 1 && (gate && gate->trusted ? true : !lookalike && !outside_gate && !undecided_);
  if (single) return candidates.front();
  undecided_ = undecided_ || candidates.size() > 1;
  out.miss = Miss::kAmbiguous;
  for (const int i : candidates) out.candidates.push_back(regions[static_cast<std::size_t>(i)]);
  return -1;
}

BandDetection Tracker::reacquire(const cv::Mat& bgr, double t_s, const ImageGate* gate) {
  BandDetection out;
  out.searched = true;
  last_scan_frame_ = frames_;
  const std::vector<ColourRegion> regions =
      search_whole_frame(bgr, options_.search_downsample, options_.min_blob_area_px * 0.5);
  const int i = choose(regions, t_s, gate, out);
  bool found = false;
  if (i >= 0) {
    const cv::Rect box = regions[static_cast<std::size_t>(i)].box_px;
    const int margin = static_cast<int>(options_.search_margin_px);
    const cv::Rect roi = detail::grow(box, margin / 2 + 4, bgr.size());
    cv::Mat hsv, mask;
    const Blob b = segment(bgr, roi, detail::grow(box, 2, bgr.size()), &hsv, &mask);
    if (plausible(b, false)) {
      accept(b, hsv, mask, true, out);
      found = true;
    } else {
      out.miss = Miss::kNotInView;
    }
  }
  // The look-alikes: with the band found, every other region; without, only those that are certainly
  // not the band: one that is not the band only by the fusion's word, or smaller than the band, may
  // be the band coming back, and must not be barred as a look-alike.
  std::vector<ColourRegion> others;
  const cv::Rect band = detail::grow(window_, 2, bgr.size());  // the pieces of the band found
  for (const ColourRegion& r : regions)
    if (found ? (r.box_px & band).area() == 0 : certainly_not_band(r, t_s)) others.push_back(r);
  lookalikes_.update(others, t_s);
  if (!found) {
    ++lost_streak_;
    ++lost_frames_;
  }
  return out;
}

}  // namespace armtrack::vision
