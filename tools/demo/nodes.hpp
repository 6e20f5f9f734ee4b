#pragma once
// The processes of `armtrack demo`, each its own executable on the loopback domain: the recorder and
// the fusion node, then the sensors — simulated (the IMU replayed by armtrack-live-feed on the clock
// of the vision node, which tracks the rendered video.avi: real pixels through the real tracker) or
// real (the vision node on --camera, the IMU node on --can). Stopped in order: sensors, fusion, the
// session closed, then the recorder, so that the recorder stores everything and closes the session.
#include <armtrack/live/process.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace armtrack::demo {

struct DemoOptions {
  std::string pattern = "circle";  // sim pattern: circle, rectangle, reach, feeding, flexion
  double duration = 30.0;          // s of tracking (with --camera/--can: 0 = until Ctrl-C)
  int64_t seed = 1;                // sim seed
  std::string patient = "DEMO";    // patient code of the demo session
  std::string db;                  // recorder database; empty = the per-user default
  std::string summary_json;        // write the summary JSON here
  std::string out;                 // session folder; empty = $XDG_DATA_HOME/armtrack/demo/SESSION
  std::string camera;              // real camera device (e.g. /dev/video0) instead of the simulation
  std::string can;                 // real CAN interface (e.g. can0) instead of the simulated IMU
  std::string subject_yaml;        // with --camera/--can: the subject
  std::string camera_yaml;         // with --camera: the calibration
  std::string colour_model;        // with --camera: the wrist band's colour model
  double camera_latency = 0.04;    // s, simulated webcam latency of the fallback detection feed
  bool video = true;               // render the video and run the real vision node on it
  double vision_wait = 120.0;      // s to wait for the vision node's first detection
};

std::string bin(const std::string& name);  ///< build/bin/armtrack-NAME
bool built(const std::string& name);

struct Nodes {
  std::unique_ptr<live::Child> recorder, fusion;
  std::vector<std::unique_ptr<live::Child>> sensors;  ///< IMU and vision sources
  std::vector<std::string> notes;                     ///< what the demo fell back to, in plain words
  std::string vision = "none";  ///< "vision-node (rendered video)", "simulated detections", "camera DEV"
  std::string imu = "none";     ///< "simulated (live-feed)", "CAN IFACE"
  bool vision_clock = false;    ///< the IMU feed follows the vision node's clock (clock.hpp)
  std::string logs;             ///< folder of the NAME.log files
  /// The children that exited with an error since the last call ("name exited with N (log ...)").
  std::vector<std::string> failures();
  std::vector<live::Child*> all();

 private:
  std::vector<std::string> reported_;
};

/// The recorder (when built) and the fusion node.
void start_core(Nodes& n, const DemoOptions& o);
/// Simulated sensors on the session folder `dir` (video.avi/frames.csv when rendered).
void start_simulated(Nodes& n, const DemoOptions& o, const std::string& dir, const std::string& session_id);
/// "" when the real sensors asked for can be used, else why not (device missing, calibration not given).
std::string real_problem(const DemoOptions& o);
/// Real sensors (check real_problem() first): the vision node on --camera, the IMU node on --can.
void start_real(Nodes& n, const DemoOptions& o, const std::string& session_id);
/// Stops the sensors, then the fusion node, calls `close_session`, waits (up to 5 s) until
/// `closed_stored` says the recorder stored the close, stops the recorder. Returns the recorder's
/// exit code (-1 without a recorder).
int stop_all(Nodes& n, const std::function<void()>& close_session,
             const std::function<bool()>& closed_stored);

/// "" when `iface` is a CAN interface that is up, else why not.
std::string can_problem(const std::string& iface);

}  // namespace armtrack::demo
