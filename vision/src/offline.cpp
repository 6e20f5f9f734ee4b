#include <armtrack/vision/offline.hpp>

#include <algorithm>
#include <map>
#include <optional>

namespace armtrack::vision {

cv::VideoCapture open_video(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw VisionError(file.string() + ": no such video file");
  // FFmpeg decodes every file format armtrack writes or expects (MJPG AVI, MP4); OpenCV's own MJPEG
  // reader is the fallback. Not CAP_ANY: its GStreamer and image-sequence backends print errors for
  // a file that is no video and leave leaks behind (seen by LeakSanitizer in libusb/gst plugins).
  cv::VideoCapture cap(file.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) cap.open(file.string(), cv::CAP_OPENCV_MJPEG);
  if (!cap.isOpened()) {
    throw VisionError(file.string() +
                      ": expected a video OpenCV can decode (MJPG AVI, MP4, ...), got a file it cannot open");
  }
  return cap;
}

cv::VideoWriter open_mjpeg_writer(const std::filesystem::path& file, double fps, cv::Size size) {
  const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  // OpenCV 4.6's built-in MJPEG writer produced frames FFmpeg decodes as corrupt ("error dc"):
  // FFmpeg's encoder first.
  cv::VideoWriter w(file.string(), cv::CAP_FFMPEG, fourcc, fps, size);
  if (!w.isOpened()) w.open(file.string(), cv::CAP_OPENCV_MJPEG, fourcc, fps, size);
  if (!w.isOpened()) throw VisionError(file.string() + ": cannot open for writing an MJPG video");
  return w;
}

ColourModel model_from_video(const std::filesystem::path& video, const std::vector<ColourSample>& samples,
                             const ColourModelOptions& options) {
  if (samples.empty()) throw VisionError("colour samples: expected at least one point on the band, got none");
  std::map<int, std::vector<cv::Point2d>> by_frame;
  for (const auto& s : samples) by_frame[s.frame].push_back(s.p_px);
  cv::VideoCapture cap = open_video(video);
  ColourModelBuilder builder(options);
  int index = 0;
  cv::Mat frame;
  for (const auto& [wanted, points] : by_frame) {
    while (index <= wanted) {
      if (!cap.read(frame) || frame.empty()) {
        throw VisionError(video.string() + ": colour sample in frame " + std::to_string(wanted) +
                          ", but the video ends after " + std::to_string(index) + " frames");
      }
      ++index;
    }
    builder.add(frame, points, wanted);
  }
  return builder.build();
}

namespace {

// Where tracking starts: the earliest sampled frame's points, else the model's saved region.
void start(Tracker& tracker, const ColourModel& model, const OfflineOptions& o,
           const std::vector<FrameTime>& times) {
  if (o.samples.empty()) {
    tracker.start_near(model.band_box_px, model.band_area_px);
    return;
  }
  int first = o.samples.front().frame;
  for (const auto& s : o.samples) first = std::min(first, s.frame);
  if (first < 0 || static_cast<std::size_t>(first) >= times.size()) {
    throw VisionError("colour samples: expected the first sampled frame among the " +
                      std::to_string(times.size()) + " frames of frames.csv, got frame " +
                      std::to_string(first));
  }
  std::vector<cv::Point2d> points;
  for (const auto& s : o.samples)
    if (s.frame == first) points.push_back(s.p_px);
  tracker.start_at(points, times[static_cast<std::size_t>(first)].t);
}

}  // namespace

std::string refusal_message(const BandDetection& d) {
  if (d.miss != Miss::kAmbiguous || d.candidates.empty()) return {};
  std::string at;
  for (std::size_t i = 0; i < d.candidates.size() && i < 4; ++i) {
    const auto& b = d.candidates[i].box_px;
    at += (i == 0                         ? ""
           : i + 1 == d.candidates.size() ? " and "
                                          : ", ") +
          std::string("(") + std::to_string(b.x + b.width / 2) + ", " + std::to_string(b.y + b.height / 2) +
          ")";
  }
  const std::string what =
      d.candidates.size() == 1
          ? "1 region of the band's colour is in view, at " + at +
                ", but another was in view beside it before,"
          : std::to_string(d.candidates.size()) + " regions of the band's colour are in view, at " + at + ",";
  return what +
         " and nothing says which one is the band: not guessing (mark the band with colour samples, "
         "start from a model saved with the band's region, or give the fusion's prediction)";
}

OfflineTrack track_video(const std::filesystem::path& video, const std::vector<FrameTime>& times,
                         const ColourModel& model, const OfflineOptions& options, std::string* warning) {
  cv::VideoCapture cap = open_video(video);
  Tracker tracker(model, options.tracker);
  start(tracker, model, options, times);
  LookalikeNotice notice;
  std::string refused;  // the last refusal said, not repeated frame after frame
  OfflineTrack out;
  cv::Mat frame;
  while (cap.read(frame) && !frame.empty()) {
    const std::size_t k = static_cast<std::size_t>(out.video_frames++);
    if (k >= times.size()) continue;  // count the rest for the warning
    FrameInput in;
    in.t_s = times[k].t;
    std::optional<ImageGate> gate;
    if (const WristPrior* p = prior_for(options.priors, in.t_s, options.gate.max_age_s))
      gate = project_gate(options.camera, *p, in.t_s, options.gate);
    in.gate = gate ? &*gate : nullptr;
    out.gated_frames += gate ? 1 : 0;
    const BandDetection d = tracker.track(frame, in);
    const auto lookalikes = tracker.lookalikes();
    out.lookalike_frames += lookalikes.empty() ? 0 : 1;
    if (lookalikes.size() > out.largest_lookalikes.size()) out.largest_lookalikes = lookalikes;
    if (options.say && d.searched) {
      if (const auto m = notice.update(lookalikes); !m.empty()) options.say(static_cast<int>(k), m);
      const std::string r = refusal_message(d);
      if (!r.empty() && r != refused) options.say(static_cast<int>(k), r);
      refused = r;
    }
    est::PixelDetection p;
    p.t = times[k].t;
    if (d.found) p.uv_px = Eigen::Vector2d(d.centroid_px.x, d.centroid_px.y);
    out.detections.push_back(p);
    out.frames.push_back(d);
  }
  if (out.video_frames == 0) throw VisionError(video.string() + ": expected video frames, decoded none");
  out.last_box_px = tracker.last_box();
  out.last_area_px = tracker.reference_area_px();
  if (warning && static_cast<std::size_t>(out.video_frames) != times.size()) {
    *warning =
        video.string() + " has " + std::to_string(out.video_frames) + " frames, frames.csv " +
        std::to_string(times.size()) + " rows: tracked the first " +
        std::to_string(std::min<std::size_t>(times.size(), static_cast<std::size_t>(out.video_frames)));
  }
  return out;
}

}  // namespace armtrack::vision
