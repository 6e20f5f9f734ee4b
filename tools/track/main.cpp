// armtrack track VIDEO --frames frames.csv (--colour-samples samples.csv | --model model.yaml)
//                      [--save-model model.yaml] [--camera camera.yaml [--subject subject.yaml]]
//                      [--states states.csv] -o detections.csv
// Offline wrist-band tracking: colour model by sampling (paper section 5.1), CAMSHIFT tracking from
// where the samples mark the band, one detections.csv row per frame (empty u,v when there is no
// detection). Other objects of the band's colour are named on stderr; --states gates reacquisitions
// with the fusion's wrist (issue 17).
#include <armtrack/io/session_folder.hpp>
#include <armtrack/version.hpp>
#include <armtrack/vision/offline.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace fs = std::filesystem;
using namespace armtrack;

namespace {

constexpr const char* kUsage =
    "usage: armtrack track VIDEO --frames frames.csv (--colour-samples samples.csv | --model M.yaml)\n"
    "                      [--save-model M.yaml] [--camera camera.yaml [--subject subject.yaml]]\n"
    "                      [--states states.csv] [--fixed-model] [--no-normalise] -o detections.csv\n"
    "  VIDEO              any video OpenCV reads (MJPG AVI, MP4)\n"
    "  --frames           frame,t: the exposure time of each frame (s, the IMU clock)\n"
    "  --colour-samples   frame,x,y: points on the band in the first frames (17x17 patches); tracking\n"
    "                     starts at the first sampled frame's points\n"
    "  --model            a colour model saved before with --save-model (instead of samples); tracking\n"
    "                     starts near the band's region saved with it\n"
    "  --save-model       write the colour model, with the band's last region in the video\n"
    "  --camera           camera.yaml: with --subject, how far the band can move in a frame (3 m/s at\n"
    "                     the nearest the wrist comes to the camera); needed by --states\n"
    "  --subject          subject.yaml (the shoulder and the arm's length)\n"
    "  --states           states.csv of a fusion of the same session (armtrack fuse): a band found\n"
    "                     again after a loss must be where the fusion puts the wrist\n"
    "  --fixed-model      no adaptive model update (the paper's fixed model)\n"
    "  --no-normalise     no per-frame lighting normalisation\n"
    "  -o                 output detections.csv (t,u,v)\n";

struct Args {
  fs::path video, frames, samples, model, save_model, camera, subject, states, out;
  vision::TrackerOptions tracker;
};

std::string parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto next = [&](fs::path& p) {
      if (i + 1 >= argc) return false;
      p = argv[++i];
      return true;
    };
    if (arg == "--frames") {
      if (!next(a.frames)) return "--frames: expected a file";
    } else if (arg == "--colour-samples" || arg == "--color-samples") {
      if (!next(a.samples)) return "--colour-samples: expected a file";
    } else if (arg == "--model") {
      if (!next(a.model)) return "--model: expected a file";
    } else if (arg == "--save-model") {
      if (!next(a.save_model)) return "--save-model: expected a file";
    } else if (arg == "--camera") {
      if (!next(a.camera)) return "--camera: expected a file";
    } else if (arg == "--subject") {
      if (!next(a.subject)) return "--subject: expected a file";
    } else if (arg == "--states") {
      if (!next(a.states)) return "--states: expected a file";
    } else if (arg == "-o") {
      if (!next(a.out)) return "-o: expected a file";
    } else if (arg == "--fixed-model") {
      a.tracker.model_update_rate = 0.0;
    } else if (arg == "--no-normalise") {
      a.tracker.normalise_lighting = false;
    } else if (!arg.empty() && arg[0] == '-') {
      return "unknown option '" + std::string(arg) + "'";
    } else if (a.video.empty()) {
      a.video = arg;
    } else {
      return "unexpected argument '" + std::string(arg) + "'";
    }
  }
  if (a.video.empty()) return "expected VIDEO";
  if (a.frames.empty()) return "expected --frames frames.csv";
  if (a.samples.empty() == a.model.empty()) return "expected one of --colour-samples or --model";
  if (a.out.empty()) return "expected -o detections.csv";
  if (!a.states.empty() && a.camera.empty())
    return "--states needs --camera camera.yaml (to project the wrist)";
  if (!a.subject.empty() && a.camera.empty()) return "--subject needs --camera camera.yaml";
  return {};
}

vision::ColourModel colour_model(const Args& a, vision::OfflineOptions& o) {
  if (!a.model.empty()) {
    const auto model = vision::load_colour_model(a.model);
    std::printf("colour model: %s (%d sampled pixels)%s\n", a.model.string().c_str(), model.sample_pixels,
                model.band_box_px.area() > 0 ? ", starting near the band's saved region" : "");
    return model;
  }
  o.samples = vision::read_colour_samples_csv(a.samples);
  try {
    const auto model = vision::model_from_video(a.video, o.samples, {});
    std::printf("colour model: %zu samples from %s, %d pixels\n", o.samples.size(),
                a.samples.string().c_str(), model.sample_pixels);
    return model;
  } catch (const vision::VisionError& e) {
    throw vision::VisionError(std::string(e.what()) + " (samples from " + a.samples.string() + ")");
  }
}

// The camera, the subject and the fusion's states, when given.
void gate_inputs(const Args& a, vision::OfflineOptions& o) {
  if (a.camera.empty()) return;
  o.camera = io::read_camera_yaml(a.camera);
  if (!a.subject.empty()) {
    o.tracker.max_speed_px_s = vision::max_wrist_speed_px_s(o.camera, io::read_subject_yaml(a.subject));
    std::printf("the band moves at most %.0f px/s (3 m/s at the nearest the wrist comes to the camera)\n",
                o.tracker.max_speed_px_s);
  }
  if (a.states.empty()) return;
  for (const auto& e : io::read_states_csv(a.states)) o.priors.push_back(vision::wrist_prior(e));
  std::printf("gate: the fusion's wrist from %s (%zu states)\n", a.states.string().c_str(), o.priors.size());
}

int run(const Args& a) {
  const auto times = vision::read_frames_csv(a.frames);
  vision::OfflineOptions o;
  o.tracker = a.tracker;
  vision::ColourModel model = colour_model(a, o);
  gate_inputs(a, o);
  o.say = [](int frame, const std::string& message) {
    std::fprintf(stderr, "armtrack track: frame %d: %s\n", frame, message.c_str());
  };
  std::string warning;
  const auto track = vision::track_video(a.video, times, model, o, &warning);
  if (!warning.empty()) std::fprintf(stderr, "armtrack track: warning: %s\n", warning.c_str());
  io::write_detections_csv(a.out, track.detections);
  if (!a.save_model.empty()) {
    // The model as sampled, with where the band was last seen: where the vision node starts.
    model.band_box_px = track.last_box_px;
    model.band_area_px = track.last_area_px;
    vision::save_colour_model(a.save_model, model);
  }
  std::size_t found = 0, reacquired = 0;
  for (const auto& f : track.frames) {
    found += f.found ? 1 : 0;
    reacquired += f.reacquired ? 1 : 0;
  }
  std::printf("armtrack track %s: %zu frames, %zu detections, %zu without, %zu reacquisitions -> %s\n",
              kVersion, track.frames.size(), found, track.frames.size() - found, reacquired,
              a.out.string().c_str());
  if (track.lookalike_frames > 0)
    std::printf("other objects of the band's colour were in view in %d frames (at most %zu at once)\n",
                track.lookalike_frames, track.largest_lookalikes.size());
  if (!o.priors.empty())
    std::printf("the fusion's gate covered %d of the %zu frames\n", track.gated_frames, track.frames.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && (std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  Args a;
  if (const auto err = parse_args(argc, argv, a); !err.empty()) {
    std::fprintf(stderr, "armtrack track: %s\n%s", err.c_str(), kUsage);
    return 2;
  }
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack track: %s\n", e.what());
    return 1;
  }
}
