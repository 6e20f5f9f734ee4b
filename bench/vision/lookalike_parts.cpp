#include "lookalike_parts.hpp"

#include <armtrack/vision/synthetic.hpp>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>

namespace armtrack::bench {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

double tracker_fps(const std::vector<cv::Mat>& frames, const vision::ColourModel& model,
                   const std::vector<vision::ColourSample>& samples, int reps,
                   const vision::TrackerOptions& options) {
  std::vector<cv::Point2d> start;
  for (const auto& s : samples)
    if (s.frame == samples.front().frame) start.push_back(s.p_px);
  const double t0 = thread_cpu_s();
  for (int r = 0; r < reps; ++r) {
    vision::Tracker tracker(model, options);
    tracker.start_at(start, samples.front().frame * 0.04);
    for (const auto& f : frames) (void)tracker.track(f);
  }
  const double s = thread_cpu_s() - t0;
  return reps * static_cast<double>(frames.size()) / s;
}

namespace {

int detections(const Score& s) { return static_cast<int>(s.errors_px.size()) + s.occluded - s.occluded_none; }

// The fusion's wrist as the gate sees it: 2 cm off the truth in a fixed direction (a filter's bias)
// plus 1 cm of noise per axis, 3 cm sigma, velocity from the truth's differences.
std::vector<vision::WristPrior> fusion_priors(const RenderedVideo& v) {
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Vector3d bias = Eigen::Vector3d(1.0, -1.0, 0.5).normalized() * 0.02;
  std::vector<vision::WristPrior> out;
  for (std::size_t k = 0; k < v.wrist_W.size(); ++k) {
    vision::WristPrior p;
    p.t_s = v.times[k].t;
    p.p_wrist_W = v.wrist_W[k] + bias + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (k > 0) p.v_wrist_W = (v.wrist_W[k] - v.wrist_W[k - 1]) / (v.times[k].t - v.times[k - 1].t);
    p.cov_wrist_W = Eigen::Matrix3d::Identity() * 0.03 * 0.03;
    out.push_back(p);
  }
  return out;
}

}  // namespace

void false_lock_rate(const std::vector<Score>& scores, Check check) {
  int on = 0, all = 0;
  for (const auto& s : scores) {
    on += s.on_lookalike;
    all += detections(s);
  }
  std::printf("  pooled over the look-alike scenes: %d of %d detections on a look-alike\n", on, all);
  check("false-lock rate (detections on a look-alike)", 100.0 * on / std::max(all, 1), 0.0, true, "%");
}

void start_without_samples(const std::vector<RenderedVideo>& videos, const std::vector<const char*>& names,
                           Check check) {
  for (std::size_t i = 0; i < videos.size(); ++i) {
    const auto& v = videos[i];
    auto model = vision::model_from_video(v.video, v.samples);
    model.band_box_px = {};  // a model file saved without the band's region
    model.band_area_px = 0.0;
    for (const bool gated : {false, true}) {
      vision::OfflineOptions o;
      if (gated) {
        o.priors = fusion_priors(v);
        o.camera = vision::reference_webcam();
      }
      const auto track = vision::track_video(v.video, v.times, model, o);
      const auto s = score(v, track);
      int refused = 0;
      for (const auto& d : track.frames) refused += d.miss == vision::Miss::kAmbiguous ? 1 : 0;
      std::printf(
          "  %-17s %-14s band found in %3d/%d visible frames (median %.2f px, p95 %.2f px), refused to guess "
          "in %3d, on a look-alike %d\n",
          names[i], gated ? "fusion's gate" : "no gate", s.visible - s.visible_lost, s.visible,
          quantile(s.errors_px, 0.5), quantile(s.errors_px, 0.95), refused, s.on_lookalike);
      const std::string what =
          std::string(names[i]) + (gated ? ", gated" : ", no gate") + ": on a look-alike";
      check(what.c_str(), s.on_lookalike, 0.0, true, "fr");
    }
  }
}

void lookalike_search_cost(const std::vector<cv::Mat>& frames, const RenderedVideo& video) {
  const auto model = vision::model_from_video(video.video, video.samples);
  vision::TrackerOptions off;
  off.lookalike_scan_every = 0;
  off.lookalike_scan_idle = 0;
  const double with = tracker_fps(frames, model, video.samples, 5, {});
  const double without = tracker_fps(frames, model, video.samples, 5, off);
  std::printf(
      "  per frame on the moving look-alike's video: %.3f ms with the look-alike searches, %.3f ms without "
      "(only the searches after a loss): the searches cost %.3f ms a frame\n",
      1e3 / with, 1e3 / without, 1e3 / with - 1e3 / without);
}

}  // namespace armtrack::bench
