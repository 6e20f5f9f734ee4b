// armtrack-vision-node: camera (/dev/videoN) or video file -> wrist-band tracker -> Detection on DDS
// at the camera rate with the exposure time on CLOCK_REALTIME, and NodeHealth (frame rate,
// grab-to-publish time, lost-target count, other objects of the band's colour in view) every
// --health-period seconds. The fusion's causal ArmState gates the tracker's reacquisitions (issue
// 17). SIGINT/SIGTERM stop it cleanly; a camera that disconnects is reported (NodeHealth alarm) and
// reopened.
#include "convert.hpp"
#include "fusion_link.hpp"
#include "preview.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/vision/camera_device.hpp>
#include <armtrack/vision/offline.hpp>

#include <opencv2/videoio.hpp>

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <thread>

namespace {

using namespace armtrack;

struct NodeOptions {
  std::string device;          // V4L2 camera, e.g. /dev/video0
  std::string video;           // or a video file ...
  std::string frames;          // ... with its frames.csv (frame,t)
  std::string model;           // colour model (armtrack track --save-model)
  std::string colour_samples;  // or samples (frame,x,y) in --video
  bool realtime = true;        // video: pace at the frame times, the first frame mapped to now
  std::string patient = "P001";
  std::string session;
  int64_t camera_id = 0;
  std::string node = "vision";
  double health_period = 1.0;
  double reopen_delay = 1.0;  // s between attempts to reopen a lost camera
  bool preview = false;       // a window with the image and the tracked band
  std::string camera_yaml;    // the camera's calibration (else SessionInfo's): the gate
  std::string subject_yaml;   // the arm model (else SessionInfo's): how fast the band can move
};

bool parse(int argc, char** argv, NodeOptions& o, live::ParseStatus& st) {
  live::Options opts("armtrack-vision-node",
                     "camera or video -> wrist-band tracker (CAMSHIFT) -> Detection + NodeHealth.");
  opts.add("device", o.device,
           "V4L2 camera device, e.g. /dev/video0 (frame capture times -> CLOCK_REALTIME)");
  opts.add("video", o.video, "a video file instead of a camera (needs --frames)");
  opts.add("frames", o.frames, "with --video: frames.csv (frame,t) with each frame's exposure time");
  opts.add("model", o.model, "colour model file (armtrack track --save-model)");
  opts.add("colour-samples", o.colour_samples, "with --video: samples.csv (frame,x,y) to build the model");
  opts.add("realtime", o.realtime,
           "with --video: pace at the frame times, first frame = now (--no-realtime: fast)");
  opts.add("patient", o.patient, "pseudonymous patient code (partition patient.CODE)");
  opts.add("session", o.session, "session id stamped into detections (\"\" = none open)");
  opts.add("camera-id", o.camera_id, "camera id (instance key)");
  opts.add("node", o.node, "node name in NodeHealth");
  opts.add("health-period", o.health_period, "seconds between NodeHealth reports");
  opts.add("reopen-delay", o.reopen_delay, "seconds between attempts to reopen a disconnected camera");
  opts.add("preview", o.preview,
           "show a window with the camera image, the tracked band and other objects of its colour "
           "(needs a display; Esc closes it)");
  opts.add("camera-yaml", o.camera_yaml,
           "camera.yaml to project the fusion's wrist into the image (default: the session's)");
  opts.add("subject-yaml", o.subject_yaml,
           "subject.yaml: how far the band can move between frames (default: the session's)");
  st = opts.parse(argc, argv);
  if (st != live::ParseStatus::kRun) return false;
  std::string err;
  if (o.device.empty() == o.video.empty())
    err = "expected exactly one of --device or --video";
  else if (!o.video.empty() && o.frames.empty())
    err = "--video needs --frames frames.csv";
  else if (o.model.empty() == o.colour_samples.empty())
    err = "expected exactly one of --model or --colour-samples";
  else if (!o.device.empty() && !o.colour_samples.empty())
    err = "--colour-samples works with --video only; use --model";
  else if (!qos::valid_patient_code(o.patient))
    err = "--patient: '" + o.patient + "' is not a patient code";
  if (!err.empty()) {
    std::fprintf(stderr, "armtrack-vision-node: %s\n", err.c_str());
    st = live::ParseStatus::kError;
    return false;
  }
  opts.print_effective();
  return true;
}

int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// A frame source: a V4L2 camera (capture times from the driver) or a file with frames.csv times.
class FrameSource {
 public:
  explicit FrameSource(const NodeOptions& o) : o_(o) {
    if (!o.video.empty()) {
      times_ = vision::read_frames_csv(o.frames);
      cap_ = vision::open_video(o.video);
    } else {
      open_camera();
    }
  }
  bool ok() const { return cap_.isOpened(); }
  /// --video: seconds from the first frame to frame `k` (frames.csv), the clock the tracker runs on.
  std::optional<double> video_time(int k) const {
    if (k < 0 || static_cast<std::size_t>(k) >= times_.size()) return std::nullopt;
    return times_[static_cast<std::size_t>(k)].t - times_.front().t;
  }
  const std::string& status() const { return status_; }
  /// Next frame and its exposure time (CLOCK_REALTIME ns); false at the end of a file, or when the
  /// camera is gone (then it is reopened on the next calls).
  bool next(cv::Mat& bgr, int64_t& t_ns, bool& ended) {
    ended = false;
    if (!o_.video.empty()) return next_file(bgr, t_ns, ended);
    if (!cap_.isOpened()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(o_.reopen_delay));
      open_camera();
      return false;
    }
    if (!cap_.read(bgr) || bgr.empty()) {
      if (live::stop_requested()) return false;  // the wait for a frame was cut short by SIGINT/SIGTERM
      status_ = o_.device + " disconnected, reopening";
      std::fprintf(stderr, "vision-node: %s\n", status_.c_str());
      cap_.release();
      return false;
    }
    // The V4L2 buffer time (CLOCK_MONOTONIC, ms) moved to CLOCK_REALTIME, the IMU's clock; the
    // driver's stamp is the capture, not the time we got around to processing it.
    const double ms = cap_.get(cv::CAP_PROP_POS_MSEC);
    const int64_t offset = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
    t_ns = ms > 0 ? static_cast<int64_t>(std::llround(ms * 1e6)) + offset : clock_ns(CLOCK_REALTIME);
    return true;
  }

 private:
  void open_camera() {
    cap_.open(o_.device, cv::CAP_V4L2);
    const std::string was = status_;
    status_ = cap_.isOpened() ? o_.device + " open" : vision::camera_open_failure(o_.device) + "; retrying";
    // Said once per change: a camera left unplugged retries every reopen-delay without filling the log.
    if (status_ != was) std::fprintf(stderr, "vision-node: %s\n", status_.c_str());
  }
  bool next_file(cv::Mat& bgr, int64_t& t_ns, bool& ended) {
    if (k_ >= times_.size() || !cap_.read(bgr) || bgr.empty()) {
      ended = true;
      status_ = "end of " + o_.video;
      return false;
    }
    const double t = times_[k_++].t;
    if (k_ == 1) {
      t0_ = t;
      start_ns_ = dds::now_ns();
    }
    // Session time -> now: the first frame is "now", the rest keep their spacing.
    t_ns = start_ns_ + static_cast<int64_t>(std::llround((t - t0_) * 1e9));
    if (o_.realtime)
      std::this_thread::sleep_until(std::chrono::system_clock::time_point(std::chrono::nanoseconds(t_ns)));
    status_ = o_.video + " frame " + std::to_string(k_);
    return true;
  }
  const NodeOptions& o_;
  cv::VideoCapture cap_;
  std::vector<vision::FrameTime> times_;
  std::size_t k_ = 0;
  double t0_ = 0.0;
  int64_t start_ns_ = 0;
  std::string status_;
};

// The start rule (issue 17): the colour samples' band (--video), else the model's saved region, else
// the single candidate in the fusion's gate or the single region of the band's colour in view.
vision::Tracker start_tracking(const NodeOptions& o, const FrameSource& source) {
  vision::ColourModel model;
  std::vector<vision::ColourSample> samples;
  if (o.model.empty()) {
    samples = vision::read_colour_samples_csv(o.colour_samples);
    model = vision::model_from_video(o.video, samples);
  } else {
    model = vision::load_colour_model(o.model);
  }
  vision::Tracker tracker(model);
  if (!samples.empty()) {
    int first = samples.front().frame;
    for (const auto& s : samples) first = std::min(first, s.frame);
    std::vector<cv::Point2d> points;
    for (const auto& s : samples)
      if (s.frame == first) points.push_back(s.p_px);
    const auto t = source.video_time(first);
    if (!t)
      throw vision::VisionError("colour samples: frame " + std::to_string(first) + " is not in " + o.frames);
    tracker.start_at(points, *t);
    std::fprintf(stderr, "vision-node: starting at the colour samples of frame %d\n", first);
  } else if (model.band_box_px.area() > 0) {
    tracker.start_near(model.band_box_px, model.band_area_px);
    const auto& b = model.band_box_px;
    std::fprintf(stderr, "vision-node: starting near the band's saved region (%d, %d), %dx%d px\n",
                 b.x + b.width / 2, b.y + b.height / 2, b.width, b.height);
  } else {
    std::fprintf(stderr,
                 "vision-node: %s has no saved band region: starting on the band inside the fusion's "
                 "gate, or on the only object of its colour in view\n",
                 o.model.c_str());
  }
  return tracker;
}

vision_node::FusionLinkOptions link_options(const NodeOptions& o) {
  vision_node::FusionLinkOptions l;
  l.partition = qos::patient_partition(o.patient);
  l.session = o.session;
  if (!o.camera_yaml.empty()) l.camera = io::read_camera_yaml(o.camera_yaml);
  if (!o.subject_yaml.empty()) l.subject = io::read_subject_yaml(o.subject_yaml);
  return l;
}

// What the tracker says to the user, on stderr, once per change.
struct Messages {
  vision::LookalikeNotice notice;
  std::string refusal;
  void update(const vision::BandDetection& d, const std::vector<vision::ColourRegion>& lookalikes) {
    if (!d.searched) return;
    if (const auto m = notice.update(lookalikes); !m.empty())
      std::fprintf(stderr, "vision-node: %s\n", m.c_str());
    const std::string r = vision::refusal_message(d);
    if (!r.empty() && r != refusal) std::fprintf(stderr, "vision-node: %s\n", r.c_str());
    if (d.found || !r.empty()) refusal = r;
  }
};

int run(const NodeOptions& o) {
  FrameSource source(o);
  vision::Tracker tracker = start_tracking(o, source);
  vision_node::Preview preview(o.preview);
  dds::Participant participant;
  dds::Publisher publisher(participant, qos::partition_qos(qos::patient_partition(o.patient)));
  auto det_topic = qos::make_topic<armtrack_msg_Detection>(participant);
  auto health_topic = qos::make_topic<armtrack_msg_NodeHealth>(participant);
  auto det_writer = qos::make_writer(publisher, det_topic);
  auto health_writer = qos::make_writer(publisher, health_topic);
  vision_node::FusionLink link(participant, link_options(o));
  const vision_node::Identity id{o.patient, o.session, static_cast<uint32_t>(o.camera_id)};
  live::StreamStats stats;
  stats.expected_rate_hz = qos::profile(qos::Stream::kDetection).nominal_rate_hz;
  stats.rate.reset(dds::now_ns());
  const auto period = static_cast<int64_t>(o.health_period * 1e9);
  int64_t next_health = dds::now_ns() + period;
  uint64_t frame_number = 0, gated = 0;
  int64_t first_ns = 0;
  bool ended = false;
  Messages messages;
  cv::Mat bgr;
  while (!live::stop_requested() && !ended) {
    if (link.poll())
      if (const auto v = link.max_speed_px_s()) tracker.set_max_speed_px_s(*v);
    int64_t t_ns = 0;
    if (source.next(bgr, t_ns, ended)) {
      const int64_t grabbed = dds::now_ns();
      if (frame_number == 0) first_ns = t_ns;
      const bool was_tracking = tracker.tracking();
      const auto gate = link.gate(t_ns);
      gated += gate ? 1 : 0;
      const auto d =
          tracker.track(bgr, {static_cast<double>(t_ns - first_ns) * 1e-9, gate ? &*gate : nullptr});
      det_writer.write(vision_node::to_dds(d, id, frame_number++, t_ns, 0, was_tracking), t_ns);
      stats.latency_us.add(static_cast<double>(dds::now_ns() - grabbed) * 1e-3);
      stats.rate.tick();
      const auto lookalikes = tracker.lookalikes();
      messages.update(d, lookalikes);
      preview.show(bgr, d, stats.rate.rate(dds::now_ns()), lookalikes, gate);
      ++stats.samples;
    }
    const int64_t now = dds::now_ns();
    if (now >= next_health || ended) {
      stats.matched = det_writer.publication_matched().current_count;
      const vision_node::ViewStatus view{tracker.lost_frames(), source.ok(), source.status(),
                                         tracker.lookalikes(),
                                         messages.refusal.empty() ? "" : "not guessing between look-alikes"};
      health_writer.write(vision_node::make_health(o.node, det_writer.topic_name(), id, stats, view, now));
      health_writer.write(link.health(o.node, o.patient, gated, now));
      next_health = now + period;
    }
  }
  std::fprintf(stderr, "vision-node: %s after %llu frames (%llu without the band)\n",
               ended ? "source ended" : "stopped", static_cast<unsigned long long>(stats.samples),
               static_cast<unsigned long long>(tracker.lost_frames()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  NodeOptions o;
  live::ParseStatus st;
  if (!parse(argc, argv, o, st)) return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::install_stop_handler();
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-vision-node: %s\n", e.what());
    return 1;
  }
}
