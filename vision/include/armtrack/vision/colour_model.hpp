#pragma once
// Colour model by sampling (paper section 5.1): a few points picked on the band in the first frames,
// a 17x17 patch around each, and a hue-saturation histogram of the patches with dark and grey pixels
// masked out (their hue is noise). Saved and loaded with cv::FileStorage so a patient calibrates once.
#include <opencv2/core.hpp>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace armtrack::vision {

/// Bad input at a boundary (a file, a flag, a sample point): what() says what was expected and what
/// arrived, with the file/line or frame number.
class VisionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ColourModelOptions {
  int patch_size = 17;             ///< side of the square patch around each sample point, px (paper: 17)
  int hue_bins = 30;               ///< bins over OpenCV's hue range 0..180
  int sat_bins = 8;                ///< bins over saturation 0..256
  int min_saturation = 70;         ///< pixels below are ignored: grey pixels have no reliable hue
  int min_value = 35;              ///< pixels darker than this are ignored
  int max_value = 255;             ///< pixels brighter than this are ignored (255 = keep all)
  double min_bin_fraction = 0.08;  ///< bins under this fraction of the peak are zeroed (background
                                   ///< caught in the patches)
  double centre_sigma_px = 4.0;    ///< patch pixels are weighted by a Gaussian of this sigma around the
                                   ///< sample point (0 = flat): the point is on the band, its corners
                                   ///< often are not
  bool smooth = true;              ///< blur the histogram by one bin: a few patches cannot cover the
                                   ///< shading and noise the band shows later
  int hue_window = 14;             ///< keep only hues within this of the weighted peak (OpenCV units,
                                   ///< 2 deg each; 0 = all): sleeve and skin in the patches drop out
};

/// The band's colour: an H-S histogram scaled to 0..255 (the back projection's range) plus the mean
/// BGR of the sampled frames, the reference the tracker normalises later frames to.
struct ColourModel {
  ColourModelOptions options;
  cv::Mat hist;                   ///< CV_32F, hue_bins x sat_bins, max 255
  cv::Scalar reference_mean_bgr;  ///< mean colour of the frames the samples came from
  int sample_pixels = 0;          ///< pixels that entered the histogram
  /// Where the band was last seen when the model was saved (raw image; empty = not known) and its
  /// area then (px, 0 = not known): where the vision node, which has no colour samples, starts.
  cv::Rect band_box_px;
  double band_area_px = 0.0;
  bool empty() const { return hist.empty(); }
};

/// One point on the band (colour_samples.csv row: frame,x,y).
struct ColourSample {
  int frame = 0;
  cv::Point2d p_px;
};

/// Accumulates patches from several frames, then builds the model.
class ColourModelBuilder {
 public:
  explicit ColourModelBuilder(ColourModelOptions options = {});
  /// Adds the patches around `points` of one BGR frame. Throws VisionError naming the frame and the
  /// point when a point lies outside the image.
  void add(const cv::Mat& bgr, const std::vector<cv::Point2d>& points, int frame_number = 0);
  /// Throws VisionError when no usable (saturated, bright enough) pixel was sampled.
  ColourModel build() const;

 private:
  ColourModelOptions options_;
  cv::Mat hist_;  // CV_32F weighted counts
  cv::Scalar mean_sum_bgr_;
  int frames_ = 0;
  int pixels_ = 0;
};

/// Hue-saturation histogram of `hsv` under `mask` (CV_8U, may be empty), raw counts, CV_32F.
cv::Mat hs_histogram(const cv::Mat& hsv, const cv::Mat& mask, const ColourModelOptions& options);

/// Zeroes bins below options.min_bin_fraction of the peak and scales the peak to 255.
void normalise_histogram(cv::Mat& hist, const ColourModelOptions& options);

/// The mask of pixels whose hue is usable (saturation and value in range).
cv::Mat usable_mask(const cv::Mat& hsv, const ColourModelOptions& options);

void save_colour_model(const std::filesystem::path& file, const ColourModel& model);
/// Throws VisionError naming the file and the missing or malformed field. band_box_px and
/// band_area_px are optional (files saved before they existed have neither).
ColourModel load_colour_model(const std::filesystem::path& file);

}  // namespace armtrack::vision
