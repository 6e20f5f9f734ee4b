#pragma once
// The processes of `armtrack home` and their order: the recorder and the fusion node first, the link
// (started again whenever it stops), then the sensors, session by session. Stopped in the other order,
// the link last, so that what was recorded is sent when the hospital can be reached.
#include <armtrack/live/process.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace armtrack::home {

struct HomeOptions {
  std::string patient;                 // the home's patient code
  std::string hospital = "127.0.0.1";  // the hospital's address
  std::int64_t hospital_port = 7400;   // its link port
  std::string pki;                     // this home's PKI bundle
  bool security = true;                // DDS Security on the link
  std::int64_t wan_domain = 77;        // the link's DDS domain id
  std::string wan_interface;           // interface towards the hospital ("" = Cyclone's choice)
  std::string db;                      // the home's store
  std::string logs;                    // the processes' logs
  double live_rate = 25.0;             // Hz of the live ArmState
  double watchdog = 8.0;               // s: the link's watchdog
  double trickle = 1.0;                // s: a running session's new rows go out this often
  std::string simulate;                // simulated sessions of this pattern ("" = real sensors)
  std::int64_t sessions = 1;           // simulated sessions (0 = until Ctrl-C)
  double session_duration = 180.0;     // s per simulated session
  double session_gap = 5.0;            // s between them
  std::int64_t seed = 1;               // simulator seed of the first
  std::string camera, can, subject_yaml, camera_yaml, colour_model;  // real sensors
  bool exit_when_sent = false;  // exit once the hospital has every session
  double send_timeout = 600.0;  // s to wait for that
  double duration = 0.0;        // s; 0 = until Ctrl-C or done
};

class Supervisor {
 public:
  explicit Supervisor(HomeOptions o);
  ~Supervisor();
  /// Runs until Ctrl-C, the duration, or (with exit_when_sent) every session is at the hospital.
  int run();

 private:
  std::unique_ptr<live::Child> spawn(const std::string& name, std::vector<std::string> argv);
  void keep_link();
  bool simulated_session(int k);
  bool real_sensors();
  bool wait_sent();
  /// Waits `s` seconds (or a stop) keeping the link up; false when asked to stop.
  bool wait(double s);
  void say(const std::string& line) const;
  std::string link_status() const;

  HomeOptions o_;
  std::unique_ptr<live::Child> recorder_, fusion_, link_;
  std::vector<std::unique_ptr<live::Child>> sensors_;
  int link_starts_ = 0;
  std::chrono::steady_clock::time_point next_link_start_{}, end_{};
};

}  // namespace armtrack::home
