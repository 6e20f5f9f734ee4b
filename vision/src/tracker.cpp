#include <armtrack/vision/tracker.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

#include "rects.hpp"

namespace armtrack::vision {

namespace {

using detail::grow;
using detail::runs_out;

// Channel means of every 8th pixel of every 8th row: 4800 samples of a 640x480 frame, enough for a
// global gain and far cheaper than cv::mean over the whole frame.
cv::Vec3d sparse_mean_bgr(const cv::Mat& bgr) {
  constexpr int kStep = 8;
  cv::Vec3d sum(0, 0, 0);
  int n = 0;
  for (int y = kStep / 2; y < bgr.rows; y += kStep) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = kStep / 2; x < bgr.cols; x += kStep) {
      sum += cv::Vec3d(row[x][0], row[x][1], row[x][2]);
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : sum;
}

}  // namespace

Tracker::Tracker(ColourModel model, TrackerOptions options) : model_(std::move(model)), options_(options) {
  if (model_.empty()) throw VisionError("tracker: expected a colour model, got an empty one");
  options_.lookalikes.max_speed_px_s = options_.max_speed_px_s;
  lookalikes_ = LookalikeTracks(options_.lookalikes);
  sampled_hist_ = model_.hist.clone();
  adapted_hist_ = model_.hist.clone();
  lut_.create(1, 256, CV_8UC3);
  for (int i = 0; i < 256; ++i) lut_.at<cv::Vec3b>(0, i) = cv::Vec3b::all(static_cast<uchar>(i));
}

void Tracker::reset() {
  tracking_ = false;
  have_last_ = false;
  anchor_ = Anchor::kNone;
  undecided_ = false;
  lost_streak_ = 0;
}

void Tracker::update_lighting(const cv::Mat& bgr) {
  if (!options_.normalise_lighting) return;
  const cv::Vec3d mean = sparse_mean_bgr(bgr);
  for (int c = 0; c < 3; ++c) {
    // Brightness and colour temperature drift act as per-channel gains on the whole frame; dividing
    // them out restores the sampling frames' colours (grey world relative to the reference).
    const double gain = std::clamp(model_.reference_mean_bgr[c] / std::max(mean[c], 1.0), 0.4, 2.5);
    for (int i = 0; i < 256; ++i) {
      lut_.at<cv::Vec3b>(0, i)[c] = cv::saturate_cast<uchar>(gain * i);
    }
  }
}

void Tracker::back_project(const cv::Mat& bgr_roi, cv::Mat& hsv, cv::Mat& bp) const {
  cv::Mat normalised;
  if (options_.normalise_lighting) {
    cv::LUT(bgr_roi, lut_, normalised);
  } else {
    normalised = bgr_roi;
  }
  cv::cvtColor(normalised, hsv, cv::COLOR_BGR2HSV);
  const int channels[] = {0, 1};
  const float h_range[] = {0.f, 180.f};
  const float s_range[] = {0.f, 256.f};
  const float* ranges[] = {h_range, s_range};
  cv::calcBackProject(&hsv, 1, channels, model_.hist, bp, ranges);
  // Grey and dark pixels have a random hue: they must not vote.
  bp &= usable_mask(hsv, model_.options);
}

Tracker::Blob Tracker::segment(const cv::Mat& bgr, const cv::Rect& roi, const cv::Rect& window,
                               cv::Mat* hsv_out, cv::Mat* mask_out) const {
  Blob blob;
  if (roi.area() <= 0) return blob;
  cv::Mat hsv, bp;
  back_project(bgr(roi), hsv, bp);
  cv::Rect w = (window - roi.tl()) & cv::Rect(0, 0, roi.width, roi.height);
  cv::RotatedRect box;
  if (w.area() > 0) {
    box = cv::CamShift(
        bp, w,
        cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, options_.camshift_iterations, 0.5));
  }
  // The segmented blob: the connected component of the thresholded back projection under the
  // CamShift window (or the largest one in the region when the window lost its mass), plus pieces
  // of it split off by the hand or compression (components touching its box).
  cv::Mat binary, labels, stats, centroids;
  cv::threshold(bp, binary, options_.blob_threshold, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  const cv::Rect cam =
      box.size.area() > 0 ? box.boundingRect() & cv::Rect(0, 0, roi.width, roi.height) : cv::Rect();
  int best = -1;
  int best_score = 0;
  for (int i = 1; i < n; ++i) {
    const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    const int score = cam.area() > 0 ? (r & cam).area() * 4 + area : area;
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  if (best < 0) return blob;
  const cv::Rect core(stats.at<int>(best, cv::CC_STAT_LEFT) - 3, stats.at<int>(best, cv::CC_STAT_TOP) - 3,
                      stats.at<int>(best, cv::CC_STAT_WIDTH) + 6,
                      stats.at<int>(best, cv::CC_STAT_HEIGHT) + 6);
  cv::Mat keep = cv::Mat::zeros(labels.size(), CV_8U);
  for (int i = 1; i < n; ++i) {
    const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    if (i == best || (r & core).area() > 0) keep |= (labels == i);
  }
  const cv::Moments m = cv::moments(keep, true);
  if (m.m00 <= 0.0) return blob;
  blob.valid = true;
  blob.area_px = m.m00;
  blob.centroid_px = cv::Point2d(m.m10 / m.m00 + roi.x, m.m01 / m.m00 + roi.y);
  if (options_.centroid != CentroidMethod::kPixelMean) {
    // Closing first: compression leaves a ragged edge whose notches would pass for the far rim.
    cv::Mat closed;
    cv::morphologyEx(keep, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
    if (const auto c = band_centres(closed)) {
      const cv::Point2d p = options_.centroid == CentroidMethod::kBandAxis ? c->axis : c->silhouette;
      blob.centroid_px = p + cv::Point2d(roi.x, roi.y);
    }
  }
  blob.mean_bp = cv::mean(bp, keep)[0];
  blob.bbox = cv::boundingRect(keep) + roi.tl();
  blob.ellipse = box;
  blob.ellipse.center += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
  if (hsv_out) *hsv_out = hsv;
  if (mask_out) *mask_out = keep;
  return blob;
}

bool Tracker::plausible(const Blob& b, bool check_jump) const {
  if (!b.valid) return false;
  if (b.area_px < options_.min_blob_area_px || b.area_px > options_.max_blob_area_px) return false;
  if (b.mean_bp < options_.min_mean_backprojection) return false;
  // check_jump is off for a whole-frame search's candidate: it has no prediction to stay near, so it
  // must look like the band itself.
  if (!check_jump && b.mean_bp < options_.min_reacquire_backprojection) return false;
  if (!area_fits(b.area_px)) return false;
  if (check_jump && have_last_) {
    const cv::Point2d predicted = last_centroid_px_ + velocity_px_;
    if (cv::norm(b.centroid_px - predicted) > options_.max_jump_px) return false;
  }
  return true;
}

void Tracker::accept(const Blob& b, const cv::Mat& hsv_roi, const cv::Mat& mask_roi, bool reacquired,
                     BandDetection& out) {
  out.found = true;
  out.centroid_px = b.centroid_px;
  out.ellipse = b.ellipse;
  out.area_px = b.area_px;
  const double consistency =
      ref_area_px_ > 0.0 ? std::min(b.area_px / ref_area_px_, ref_area_px_ / b.area_px) : 1.0;
  out.confidence = std::clamp(b.mean_bp / 255.0, 0.0, 1.0) * consistency;
  out.reacquired = reacquired;
  velocity_px_ = (have_last_ && !reacquired && lost_streak_ == 0) ? b.centroid_px - last_centroid_px_
                                                                  : cv::Point2d(0, 0);
  last_centroid_px_ = b.centroid_px;
  have_last_ = true;
  anchor_ = Anchor::kFix;
  anchor_px_ = b.centroid_px;
  anchor_box_px_ = b.bbox;
  anchor_t_s_ = last_t_s_;
  ref_area_px_ = ref_area_px_ > 0.0 ? 0.8 * ref_area_px_ + 0.2 * b.area_px : b.area_px;
  window_ = b.bbox;
  tracking_ = true;
  lost_streak_ = 0;
  if (!reacquired && out.confidence >= options_.min_update_confidence && options_.model_update_rate > 0.0 &&
      ++confident_frames_ % options_.update_every == 0) {
    adapt_model(hsv_roi, mask_roi);
  }
}

void Tracker::adapt_model(const cv::Mat& hsv, const cv::Mat& mask) {
  cv::Mat y = hs_histogram(hsv, mask & usable_mask(hsv, model_.options), model_.options);
  double peak = 0.0;
  cv::minMaxLoc(y, nullptr, &peak);
  if (peak <= 0.0) return;
  y *= 255.0 / peak;
  const double a = options_.model_update_rate;
  adapted_hist_ = (1.0 - a) * adapted_hist_ + a * y;
  // The anchor keeps the sampled colours in the model: a run of slightly wrong blobs can widen the
  // model but never replace it (the drift the paper warns of for the plain adaptive model).
  model_.hist = options_.anchor_weight * sampled_hist_ + (1.0 - options_.anchor_weight) * adapted_hist_;
  normalise_histogram(model_.hist, model_.options);
}

BandDetection Tracker::track(const cv::Mat& bgr, const FrameInput& input) {
  CV_Assert(!bgr.empty() && bgr.type() == CV_8UC3);
  last_t_s_ = std::isfinite(input.t_s) ? input.t_s : static_cast<double>(frames_) * options_.frame_period_s;
  ++frames_;
  update_lighting(bgr);
  if (tracking_) {
    const cv::Point shift(cvRound(velocity_px_.x), cvRound(velocity_px_.y));
    const cv::Rect predicted = window_ + shift;
    const cv::Rect roi = grow(predicted, static_cast<int>(options_.search_margin_px), bgr.size());
    cv::Mat hsv, mask;
    const Blob b = segment(bgr, roi, predicted, &hsv, &mask);
    // A blob that runs out of the search region is bigger than what was looked at: the band joined
    // by something of its colour, or something else. And one where a look-alike is predicted is that
    // look-alike, whatever its size (the band hidden beside it). Both go to the whole-frame search.
    if (plausible(b, true) && !runs_out(b.bbox, roi, bgr.size()) &&
        !lookalikes_.explains({b.bbox, b.centroid_px, b.area_px, b.mean_bp}, last_t_s_)) {
      BandDetection out;
      accept(b, hsv, mask, false, out);
      const int period =
          !lookalikes_.any_in_view() ? options_.lookalike_scan_idle : options_.lookalike_scan_every;
      if (period > 0 && frames_ - last_scan_frame_ >= static_cast<std::uint64_t>(period)) {
        scan_lookalikes(bgr, last_t_s_);
        out.searched = true;
      }
      return out;
    }
    tracking_ = false;
  }
  // Lost (or never found): search the whole frame for the band, then segment it at full resolution;
  // anything implausible is "no detection".
  return reacquire(bgr, last_t_s_, input.gate);
}

}  // namespace armtrack::vision
