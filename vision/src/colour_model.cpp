#include <armtrack/vision/colour_model.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace armtrack::vision {

cv::Mat usable_mask(const cv::Mat& hsv, const ColourModelOptions& options) {
  cv::Mat mask;
  cv::inRange(hsv, cv::Scalar(0, options.min_saturation, options.min_value),
              cv::Scalar(180, 256, options.max_value), mask);
  return mask;
}

cv::Mat hs_histogram(const cv::Mat& hsv, const cv::Mat& mask, const ColourModelOptions& options) {
  const int channels[] = {0, 1};
  const int sizes[] = {options.hue_bins, options.sat_bins};
  const float h_range[] = {0.f, 180.f};
  const float s_range[] = {0.f, 256.f};
  const float* ranges[] = {h_range, s_range};
  cv::Mat hist;
  cv::calcHist(&hsv, 1, channels, mask, hist, 2, sizes, ranges, true, false);
  return hist;
}

void normalise_histogram(cv::Mat& hist, const ColourModelOptions& options) {
  double peak = 0.0;
  cv::minMaxLoc(hist, nullptr, &peak);
  if (peak <= 0.0) return;
  // Background pixels caught in the 17x17 patches spread over many bins; the band concentrates in a
  // few. Zeroing the thin bins keeps the back projection of the background at 0.
  cv::threshold(hist, hist, options.min_bin_fraction * peak, 0.0, cv::THRESH_TOZERO);
  hist *= 255.0 / peak;
}

ColourModelBuilder::ColourModelBuilder(ColourModelOptions options) : options_(options) {
  hist_ = cv::Mat::zeros(options_.hue_bins, options_.sat_bins, CV_32F);
}

void ColourModelBuilder::add(const cv::Mat& bgr, const std::vector<cv::Point2d>& points, int frame_number) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    std::ostringstream os;
    os << "frame " << frame_number << ": expected an 8-bit BGR image, got "
       << (bgr.empty() ? "an empty image" : "type " + std::to_string(bgr.type()));
    throw VisionError(os.str());
  }
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  const int half = options_.patch_size / 2;
  for (const auto& p : points) {
    if (!(p.x >= 0.0 && p.y >= 0.0 && p.x < bgr.cols && p.y < bgr.rows)) {
      std::ostringstream os;
      os << "colour sample in frame " << frame_number << ": expected a point inside the " << bgr.cols << "x"
         << bgr.rows << " image, got (" << p.x << ", " << p.y << ")";
      throw VisionError(os.str());
    }
    const cv::Point c(cvRound(p.x), cvRound(p.y));
    const cv::Rect patch = cv::Rect(c.x - half, c.y - half, options_.patch_size, options_.patch_size) & image;
    cv::Mat hsv;
    cv::cvtColor(bgr(patch), hsv, cv::COLOR_BGR2HSV);
    const cv::Mat mask = usable_mask(hsv, options_);
    const double s2 = options_.centre_sigma_px * options_.centre_sigma_px;
    for (int y = 0; y < hsv.rows; ++y) {
      for (int x = 0; x < hsv.cols; ++x) {
        if (!mask.at<uchar>(y, x)) continue;
        const auto px = hsv.at<cv::Vec3b>(y, x);
        const double dx = x + patch.x - p.x, dy = y + patch.y - p.y;
        const double w = s2 > 0.0 ? std::exp(-0.5 * (dx * dx + dy * dy) / s2) : 1.0;
        const int hb = std::min(px[0] * options_.hue_bins / 180, options_.hue_bins - 1);
        const int sb = std::min(px[1] * options_.sat_bins / 256, options_.sat_bins - 1);
        hist_.at<float>(hb, sb) += static_cast<float>(w);
        ++pixels_;
      }
    }
  }
  mean_sum_bgr_ += cv::mean(bgr);
  ++frames_;
}

ColourModel ColourModelBuilder::build() const {
  if (pixels_ == 0) {
    throw VisionError(
        "colour model: expected saturated, bright pixels under the sample points, got none (are the "
        "points on the band? saturation >= " +
        std::to_string(options_.min_saturation) + ", value >= " + std::to_string(options_.min_value) + ")");
  }
  ColourModel model;
  model.options = options_;
  model.hist = hist_.clone();
  if (options_.smooth) {
    cv::GaussianBlur(model.hist, model.hist, cv::Size(5, 5), 1.0, 1.2, cv::BORDER_CONSTANT);
  }
  if (options_.hue_window > 0) {
    // The band is one colour: keep the hues around the peak hue (circular, hue wraps at 180).
    cv::Mat hue_profile;
    cv::reduce(model.hist, hue_profile, 1, cv::REDUCE_SUM);
    cv::Point peak;
    cv::minMaxLoc(hue_profile, nullptr, nullptr, nullptr, &peak);
    const double bin_width = 180.0 / options_.hue_bins;
    for (int h = 0; h < options_.hue_bins; ++h) {
      double d = std::abs(h - peak.y) * bin_width;
      d = std::min(d, 180.0 - d);
      if (d > options_.hue_window) model.hist.row(h).setTo(0.0);
    }
  }
  normalise_histogram(model.hist, options_);
  model.reference_mean_bgr = mean_sum_bgr_ * (1.0 / std::max(frames_, 1));
  model.sample_pixels = pixels_;
  return model;
}

void save_colour_model(const std::filesystem::path& file, const ColourModel& model) {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw VisionError(file.string() + ": cannot open for writing");
  const auto& o = model.options;
  fs << "patch_size" << o.patch_size << "hue_bins" << o.hue_bins << "sat_bins" << o.sat_bins
     << "min_saturation" << o.min_saturation << "min_value" << o.min_value << "max_value" << o.max_value
     << "min_bin_fraction" << o.min_bin_fraction << "centre_sigma_px" << o.centre_sigma_px << "hue_window"
     << o.hue_window << "smooth" << static_cast<int>(o.smooth);
  fs << "reference_mean_bgr"
     << cv::Mat(
            cv::Vec3d(model.reference_mean_bgr[0], model.reference_mean_bgr[1], model.reference_mean_bgr[2]));
  fs << "sample_pixels" << model.sample_pixels << "histogram" << model.hist;
  if (model.band_box_px.area() > 0) {
    const auto& b = model.band_box_px;
    fs << "band_box_px" << std::vector<int>{b.x, b.y, b.width, b.height} << "band_area_px"
       << model.band_area_px;
  }
}

namespace {

template <typename T>
T required(const cv::FileStorage& fs, const std::filesystem::path& file, const char* key) {
  const cv::FileNode node = fs[key];
  if (node.empty()) throw VisionError(file.string() + ": expected field '" + key + "', missing");
  T value{};
  node >> value;
  return value;
}

// The optional last-known region: 4 non-negative integers (left, top, width, height) and an area.
void read_band_region(const cv::FileStorage& fs, const std::filesystem::path& file, ColourModel& m) {
  const cv::FileNode box = fs["band_box_px"];
  if (box.empty()) return;
  std::vector<int> b;
  try {
    box >> b;
  } catch (const cv::Exception&) {
    b.clear();
  }
  if (b.size() != 4 || b[0] < 0 || b[1] < 0 || b[2] <= 0 || b[3] <= 0) {
    throw VisionError(file.string() +
                      ": expected 'band_box_px' as 4 integers (left, top, width > 0, height > 0), got "
                      "something else");
  }
  m.band_box_px = cv::Rect(b[0], b[1], b[2], b[3]);
  const cv::FileNode area = fs["band_area_px"];
  if (!area.empty()) area >> m.band_area_px;
  if (!(m.band_area_px >= 0.0 && std::isfinite(m.band_area_px)))
    throw VisionError(file.string() + ": expected 'band_area_px' as a number >= 0");
}

}  // namespace

ColourModel load_colour_model(const std::filesystem::path& file) {
  cv::FileStorage fs;
  try {
    fs.open(file.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw VisionError(file.string() +
                      ": expected an OpenCV FileStorage colour model, got a parse error: " + e.msg);
  }
  if (!fs.isOpened()) throw VisionError(file.string() + ": cannot open the colour model");
  ColourModel m;
  auto& o = m.options;
  o.patch_size = required<int>(fs, file, "patch_size");
  o.hue_bins = required<int>(fs, file, "hue_bins");
  o.sat_bins = required<int>(fs, file, "sat_bins");
  o.min_saturation = required<int>(fs, file, "min_saturation");
  o.min_value = required<int>(fs, file, "min_value");
  o.max_value = required<int>(fs, file, "max_value");
  o.min_bin_fraction = required<double>(fs, file, "min_bin_fraction");
  o.centre_sigma_px = required<double>(fs, file, "centre_sigma_px");
  o.hue_window = required<int>(fs, file, "hue_window");
  o.smooth = required<int>(fs, file, "smooth") != 0;
  const cv::Mat mean = required<cv::Mat>(fs, file, "reference_mean_bgr");
  m.sample_pixels = required<int>(fs, file, "sample_pixels");
  m.hist = required<cv::Mat>(fs, file, "histogram");
  if (mean.total() != 3 || mean.type() != CV_64F) {
    throw VisionError(file.string() + ": expected 'reference_mean_bgr' as 3 doubles");
  }
  m.reference_mean_bgr = cv::Scalar(mean.at<double>(0), mean.at<double>(1), mean.at<double>(2));
  read_band_region(fs, file, m);
  if (m.hist.type() != CV_32F || m.hist.rows != o.hue_bins || m.hist.cols != o.sat_bins) {
    std::ostringstream os;
    os << file.string() << ": expected 'histogram' as " << o.hue_bins << "x" << o.sat_bins << " float, got "
       << m.hist.rows << "x" << m.hist.cols << " type " << m.hist.type();
    throw VisionError(os.str());
  }
  return m;
}

}  // namespace armtrack::vision
