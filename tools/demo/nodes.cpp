#include "nodes.hpp"

#include <armtrack/vision/camera_device.hpp>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace armtrack::demo {

std::string bin(const std::string& name) { return live::self_dir() + "/armtrack-" + name; }
bool built(const std::string& name) { return fs::exists(bin(name)); }

namespace {
std::unique_ptr<live::Child> spawn(const Nodes& n, const std::string& name,
                                   const std::vector<std::string>& argv) {
  return std::make_unique<live::Child>(name, argv, n.logs + "/" + name + ".log");
}
}  // namespace

std::vector<live::Child*> Nodes::all() {
  std::vector<live::Child*> v;
  if (recorder) v.push_back(recorder.get());
  if (fusion) v.push_back(fusion.get());
  for (auto& s : sensors) v.push_back(s.get());
  return v;
}

std::vector<std::string> Nodes::failures() {
  std::vector<std::string> out;
  for (live::Child* c : all()) {
    if (c->running() || c->exit_code() == 0) continue;
    if (std::find(reported_.begin(), reported_.end(), c->name()) != reported_.end()) continue;
    reported_.push_back(c->name());
    out.push_back(c->name() + " exited with " + std::to_string(c->exit_code()) + " (log " + logs + "/" +
                  c->name() + ".log)");
  }
  return out;
}

void start_core(Nodes& n, const DemoOptions& o) {
  if (built("recorder")) {
    std::vector<std::string> argv = {bin("recorder"), "--patient", o.patient};
    if (!o.db.empty()) argv.insert(argv.end(), {"--db", o.db});
    n.recorder = spawn(n, "recorder", argv);
  } else {
    n.notes.push_back("armtrack-recorder is not built: the session is saved as a folder only");
  }
  n.fusion = spawn(n, "fusion-node", {bin("fusion-node"), "--patients", o.patient});
}

void start_simulated(Nodes& n, const DemoOptions& o, const std::string& dir, const std::string& session_id) {
  const bool video = fs::exists(fs::path(dir) / "video.avi") && fs::exists(fs::path(dir) / "frames.csv") &&
                     fs::exists(fs::path(dir) / "colour_samples.csv") && built("vision-node");
  // The simulated IMU (the "simulated IMU"): imu.csv replayed in real time. With the vision
  // node it waits for the node's first detection and takes its clock (clock.hpp), so that the IMU
  // and the tracker's exposure times agree to the nanosecond; without, sample time 0 = start + 1 s.
  std::vector<std::string> imu = {bin("live-feed"), "--session", dir, "--patients", o.patient, "--imu"};
  if (video) imu.insert(imu.end(), {"--clock-from-detections", "--wait", std::to_string(o.vision_wait)});
  n.sensors.push_back(spawn(n, "imu", imu));
  n.imu = "simulated (armtrack-live-feed of imu.csv)";
  n.vision_clock = video;
  if (video) {
    // Real pixels through the real tracker, paced to the wall clock (--realtime: the first frame's
    // session time maps to the moment the node reads it).
    n.sensors.push_back(spawn(
        n, "vision-node",
        {bin("vision-node"), "--patient", o.patient, "--session", session_id, "--video", dir + "/video.avi",
         "--frames", dir + "/frames.csv", "--colour-samples", dir + "/colour_samples.csv", "--realtime"}));
    n.vision = "vision-node (rendered video.avi through the tracker)";
    return;
  }
  n.notes.push_back(
      std::string("NOTE: ") +
      (!built("vision-node") ? "armtrack-vision-node is not built"
       : !built("render")    ? "armtrack-render is not built (no video)"
                             : "no rendered video in the session folder") +
      ": publishing the SIMULATED detections of detections.csv (not pixels through the tracker)");
  n.sensors.push_back(spawn(n, "vision",
                            {bin("live-feed"), "--session", dir, "--patients", o.patient, "--detections",
                             "--camera-latency", std::to_string(o.camera_latency)}));
  n.vision = "simulated detections (armtrack-live-feed of detections.csv)";
}

std::string can_problem(const std::string& iface) {
  const fs::path sys = fs::path("/sys/class/net") / iface;
  if (!fs::exists(sys))
    return "there is no network interface " + iface +
           " (is the CAN adapter plugged in? `ip link show` lists the interfaces)";
  std::ifstream type_in(sys / "type");
  int type = 0;
  type_in >> type;
  if (type != 280)  // ARPHRD_CAN
    return iface + " is not a CAN interface (its link type is " + std::to_string(type) + ", CAN is 280)";
  std::ifstream state_in(sys / "operstate");
  std::string state;
  state_in >> state;
  if (state == "down")
    return iface + " is down (bring it up: sudo ip link set " + iface + " up type can bitrate 1000000)";
  return {};
}

std::string real_problem(const DemoOptions& o) {
  if (!o.camera.empty()) {
    if (!built("vision-node")) return "--camera needs armtrack-vision-node, which is not built";
    if (auto p = vision::camera_problem(o.camera); !p.empty()) return p;
    if (o.colour_model.empty())
      return "--camera needs --colour-model FILE, the wrist band's colour model (armtrack track "
             "--save-model)";
    if (o.camera_yaml.empty())
      return "--camera needs --camera-yaml FILE, the camera's calibration (armtrack calibrate)";
  }
  if (!o.can.empty()) {
    if (!built("imu-node")) return "--can needs armtrack-imu-node, which is not built";
    if (auto p = can_problem(o.can); !p.empty()) return p;
  }
  return {};
}

void start_real(Nodes& n, const DemoOptions& o, const std::string& session_id) {
  if (!o.can.empty()) {
    n.sensors.push_back(spawn(
        n, "imu-node", {bin("imu-node"), "--can", o.can, "--patient", o.patient, "--session", session_id}));
    n.imu = "CAN " + o.can + " (armtrack-imu-node)";
  } else {
    n.notes.push_back("no --can: no IMU, so the fusion node raises IMU missing and publishes no arm state");
  }
  if (!o.camera.empty()) {
    n.sensors.push_back(spawn(n, "vision-node",
                              {bin("vision-node"), "--device", o.camera, "--model", o.colour_model,
                               "--patient", o.patient, "--session", session_id}));
    n.vision = "camera " + o.camera + " (armtrack-vision-node)";
  } else {
    n.notes.push_back("no --camera: inertial-only tracking (no detections)");
  }
}

int stop_all(Nodes& n, const std::function<void()>& close_session,
             const std::function<bool()>& closed_stored) {
  for (auto& s : n.sensors) s->signal(SIGINT);
  for (auto& s : n.sensors) s->stop();
  std::this_thread::sleep_for(200ms);  // the fusion node's last states reach the recorder
  if (n.fusion) n.fusion->stop();
  close_session();
  if (!n.recorder) return -1;
  // The recorder closes the session when SESSION_CLOSED arrives; wait until the store says so.
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (n.recorder->running() && std::chrono::steady_clock::now() < end && !closed_stored())
    std::this_thread::sleep_for(100ms);
  return n.recorder->stop(10s);
}

}  // namespace armtrack::demo
