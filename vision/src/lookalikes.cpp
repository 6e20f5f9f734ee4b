#include <armtrack/vision/lookalikes.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace armtrack::vision {

std::vector<ColourRegion> colour_regions(const cv::Mat& bp, int factor, int threshold, double min_area_px,
                                         double min_mean_bp) {
  cv::Mat binary, labels, stats, centroids;
  cv::threshold(bp, binary, threshold, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  const double f = factor, f2 = f * f;
  // Every blob's back projection summed in one pass (a mask per blob costs more than the rest of
  // the search together in a cluttered room).
  std::vector<double> sum(static_cast<std::size_t>(n), 0.0);
  for (int y = 0; y < bp.rows; ++y) {
    const int* label = labels.ptr<int>(y);
    const uchar* value = bp.ptr<uchar>(y);
    for (int x = 0; x < bp.cols; ++x)
      if (label[x] > 0) sum[static_cast<std::size_t>(label[x])] += value[x];
  }
  std::vector<ColourRegion> out;
  for (int i = 1; i < n; ++i) {
    const int pixels = stats.at<int>(i, cv::CC_STAT_AREA);
    const double area = pixels * f2;
    if (area < min_area_px) continue;
    const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const double mean_bp = sum[static_cast<std::size_t>(i)] / pixels;
    if (mean_bp < min_mean_bp) continue;
    ColourRegion c;
    c.box_px = cv::Rect(r.x * factor, r.y * factor, r.width * factor, r.height * factor);
    // Pixel centres: a low-resolution pixel i covers full-resolution pixels f i .. f i + f - 1.
    c.centroid_px = cv::Point2d((centroids.at<double>(i, 0) + 0.5) * f - 0.5,
                                (centroids.at<double>(i, 1) + 0.5) * f - 0.5);
    c.area_px = area;
    c.mean_bp = mean_bp;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const ColourRegion& a, const ColourRegion& b) { return a.area_px > b.area_px; });
  return out;
}

int LookalikeTracks::best_match(const ColourRegion& r, double t_s) const {
  int best = -1;
  double best_d = 0.0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& k = tracks_[i];
    const double ratio = r.area_px / std::max(k.region.area_px, 1.0);
    if (ratio > options_.max_area_ratio || ratio < 1.0 / options_.max_area_ratio) continue;
    const double dt = std::max(t_s - k.t_seen_s, 0.0);
    const cv::Point2d predicted = k.region.centroid_px + k.velocity_px_s * dt;
    // A look-alike is where its velocity takes it, give or take what it can change in dt, but never
    // farther than its own size: one that has been out of sight for a while must turn up about
    // where it was, or it is something new (else a stale one would "explain" the band itself).
    const double size = std::max(k.region.box_px.width, k.region.box_px.height);
    const double tolerance = options_.margin_px + std::min({0.5 * options_.accel_px_s2 * dt * dt,
                                                            2.0 * options_.max_speed_px_s * dt, size});
    const double d = cv::norm(r.centroid_px - predicted);
    if (d <= tolerance && (best < 0 || d < best_d)) {
      best = static_cast<int>(i);
      best_d = d;
    }
  }
  return best;
}

bool LookalikeTracks::explains(const ColourRegion& r, double t_s) const { return best_match(r, t_s) >= 0; }

void LookalikeTracks::update(const std::vector<ColourRegion>& regions, double t_s) {
  for (auto& k : tracks_) k.seen_last = false;
  std::vector<Track> fresh;
  for (const auto& r : regions) {
    if (r.area_px < options_.min_area_px) continue;
    const int i = best_match(r, t_s);
    if (i < 0 || tracks_[static_cast<std::size_t>(i)].seen_last) {
      fresh.push_back({r, {0, 0}, t_s, true});
      continue;
    }
    Track& k = tracks_[static_cast<std::size_t>(i)];
    const double dt = t_s - k.t_seen_s;
    if (dt > 1e-6) {
      const cv::Point2d v = (r.centroid_px - k.region.centroid_px) / dt;
      // Two searches apart, the step is the velocity; averaged with the last one against jitter.
      k.velocity_px_s = k.velocity_px_s == cv::Point2d(0, 0) ? v : 0.5 * (k.velocity_px_s + v);
    }
    k.region = r;
    k.t_seen_s = t_s;
    k.seen_last = true;
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& k) { return t_s - k.t_seen_s > options_.forget_s; }),
                tracks_.end());
  tracks_.insert(tracks_.end(), fresh.begin(), fresh.end());
}

bool LookalikeTracks::any_in_view() const {
  return std::any_of(tracks_.begin(), tracks_.end(), [](const Track& k) { return k.seen_last; });
}

std::vector<ColourRegion> LookalikeTracks::in_view() const {
  std::vector<ColourRegion> out;
  for (const auto& k : tracks_)
    if (k.seen_last) out.push_back(k.region);
  std::sort(out.begin(), out.end(),
            [](const ColourRegion& a, const ColourRegion& b) { return a.area_px > b.area_px; });
  return out;
}

namespace {

// "(570, 64), 60x50 px" of a region: its box's centre and size.
std::string where(const ColourRegion& r, const char* times) {
  char s[96];
  std::snprintf(s, sizeof s, "(%d, %d), %d%s%d px", r.box_px.x + r.box_px.width / 2,
                r.box_px.y + r.box_px.height / 2, r.box_px.width, times, r.box_px.height);
  return s;
}

}  // namespace

std::string lookalike_warning(const std::vector<ColourRegion>& lookalikes) {
  if (lookalikes.empty()) return {};
  const ColourRegion& big = lookalikes.front();
  if (lookalikes.size() == 1)
    return "another object of the band's colour is in view at " + where(big, "\u00d7") +
           ": move it out of view, or use a band of another colour";
  return std::to_string(lookalikes.size()) +
         " other objects of the band's colour are in view, the largest at " + where(big, "\u00d7") +
         ": move them out of view, or use a band of another colour";
}

std::string LookalikeNotice::update(const std::vector<ColourRegion>& in_view) {
  if (in_view.size() == told_) return {};
  const std::size_t before = told_;
  told_ = in_view.size();
  if (in_view.empty())
    return before == 1 ? "the other object of the band's colour is out of view"
                       : "the other objects of the band's colour are out of view";
  return lookalike_warning(in_view);
}

std::string lookalike_status(const std::vector<ColourRegion>& lookalikes) {
  if (lookalikes.empty()) return {};
  if (lookalikes.size() == 1)
    return "1 object of the band's colour in view at " + where(lookalikes.front(), "x") +
           ": move it away or change the band";
  return std::to_string(lookalikes.size()) + " objects of the band's colour in view, largest at " +
         where(lookalikes.front(), "x") + ": move them away or change the band";
}

}  // namespace armtrack::vision
