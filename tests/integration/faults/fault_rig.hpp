#pragma once
// What the fault tests share: a simulated session folder, a recorder writing its log to a file, a
// session opener and IMU/detection feeds as real processes on loopback DDS, and a look at the store.
#include <armtrack/io/session_folder.hpp>
#include <armtrack/store/database.hpp>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/process.hpp"

namespace armtrack::faults {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using armtrack::testing::Process;

inline std::string exe(const std::string& name) { return armtrack::testing::bin_dir() + "/armtrack-" + name; }

/// A folder removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& what) {
    path = fs::temp_directory_path() / ("armtrack-faults-" + what + "-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// `armtrack sim` into dir/sim (seconds long).
inline fs::path simulate(const fs::path& dir, int seconds) {
  const auto out = dir / "sim";
  Process sim({exe("sim"), "--pattern", "circle", "--duration", std::to_string(seconds), "-o", out.string()});
  if (sim.wait(120s) != 0) throw std::runtime_error("armtrack sim failed");
  return out;
}

/// A process whose stdout and stderr go to `log` (through sh -c exec: the pid is the program's);
/// `env` ("NAME=VALUE ...") is set for it alone.
inline std::unique_ptr<Process> logged(const std::vector<std::string>& argv, const fs::path& log,
                                       const std::string& env = "") {
  std::string cmd = env.empty() ? "exec" : "exec env " + env;
  for (const auto& a : argv) cmd += " '" + a + "'";
  cmd += " >'" + log.string() + "' 2>&1";
  return std::make_unique<Process>(std::vector<std::string>{"/bin/sh", "-c", cmd});
}

inline std::string read_file(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Polls `log` until it contains `text` (or the timeout).
inline bool log_says(const fs::path& log, const std::string& text, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (read_file(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

/// The sessions of a store, read as `sessions list` does while a recorder writes (no check).
inline std::vector<store::SessionRow> sessions(const fs::path& db) {
  try {
    store::Database d(db, store::OpenOptions::watcher());
    return d.list_sessions();
  } catch (const std::exception&) {
    return {};
  }
}

/// IMU rows of session `key` stored so far.
inline std::size_t imu_rows(const fs::path& db, store::SessionKey key) {
  try {
    store::Database d(db, store::OpenOptions::watcher());
    return d.imu(key).size();
  } catch (const std::exception&) {
    return 0;
  }
}

/// Polls until the patient's session is in the store with a status other than open.
inline std::optional<store::SessionRow> wait_closed(const fs::path& db, const std::string& patient,
                                                    std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    for (const auto& s : sessions(db))
      if (s.meta.patient_id == patient && s.status != store::SessionStatus::kOpen) return s;
    std::this_thread::sleep_for(100ms);
  }
  return std::nullopt;
}

/// A recorded live session: recorder (log in dir/recorder.log), opener, IMU and detection feeds.
struct RecordedSession {
  RecordedSession(const fs::path& dir, const fs::path& sim, const fs::path& db, std::string patient_code,
                  std::vector<std::string> recorder_args = {}, const std::string& feed_flag = "",
                  const std::string& env = "")
      : patient(std::move(patient_code)), sim_dir(sim), recorder_log(dir / "recorder.log") {
    std::vector<std::string> rec = {exe("recorder"), "--patient", patient, "--db", db.string()};
    rec.insert(rec.end(), recorder_args.begin(), recorder_args.end());
    recorder = logged(rec, recorder_log, env);
    std::this_thread::sleep_for(1500ms);  // its readers matched before anything is published
    opener = logged({exe("session"), "start", "--patient", patient, "--subject",
                     (sim / "subject.yaml").string(), "--camera", (sim / "camera.yaml").string()},
                    dir / "opener.log");
    imu = logged(feed("--imu", feed_flag), dir / "imu-feed.log", env);
    det = logged(feed("--detections", feed_flag), dir / "det-feed.log", env);
  }
  std::vector<std::string> feed(const std::string& what, const std::string& flag = "") const {
    std::vector<std::string> v = {exe("live-feed"), "--session", sim_dir.string(),
                                  "--patients",     patient,     what};
    if (!flag.empty()) v.push_back(flag);
    return v;
  }
  /// Waits for the feeds to end, closes the session (opener SIGINT) and stops the recorder.
  bool finish() {
    const int imu_rc = imu->wait(120s), det_rc = det->wait(20s);
    if (imu_rc != 0 || det_rc != 0)
      std::printf("feeds ended with %d (IMU) and %d (detections)\n", imu_rc, det_rc);
    const bool fed = imu_rc == 0 && det_rc == 0;
    std::this_thread::sleep_for(500ms);
    opener->signal(SIGINT);
    opener->wait(10s);
    std::this_thread::sleep_for(1s);
    recorder->signal(SIGINT);
    const int rc = recorder->wait(30s);
    if (rc != 0) std::printf("the recorder ended with %d\n", rc);
    return fed && rc == 0;
  }
  std::string patient;
  fs::path sim_dir, recorder_log;
  std::unique_ptr<Process> recorder, opener, imu, det;
};

}  // namespace armtrack::faults
