#include "supervisor.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/live/session.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/store/database.hpp>
#include <armtrack/store/replication.hpp>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

namespace armtrack::home {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {
std::string bin(const std::string& name) { return live::self_dir() + "/armtrack-" + name; }
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

Supervisor::Supervisor(HomeOptions o) : o_(std::move(o)) {
  fs::create_directories(o_.logs);
  if (fs::path(o_.db).has_parent_path()) fs::create_directories(fs::path(o_.db).parent_path());
  end_ = std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(o_.duration > 0 ? o_.duration : 1e9));
}

Supervisor::~Supervisor() {
  for (auto& s : sensors_) s->stop();
  if (fusion_) fusion_->stop();
  if (recorder_) recorder_->stop(10s);
  if (link_) link_->stop();
}

void Supervisor::say(const std::string& line) const {
  std::fprintf(stderr, "%s home: %s\n", link::clock_text(dds::now_ns()).c_str(), line.c_str());
  std::fflush(stderr);
}

std::unique_ptr<live::Child> Supervisor::spawn(const std::string& name, std::vector<std::string> argv) {
  argv.insert(argv.begin(), bin(name));
  return std::make_unique<live::Child>(name, argv, o_.logs + "/" + name + ".log");
}

// The link is started again after it stops (its watchdog found the connection stuck, or it failed);
// a second apart at first, at most every 10 s when it keeps failing at once.
void Supervisor::keep_link() {
  if (link_ && link_->running()) return;
  const auto now = std::chrono::steady_clock::now();
  if (link_) {
    const int rc = link_->exit_code();
    if (rc == 2)
      throw std::runtime_error("the link refused its configuration (see " + o_.logs + "/home-link.log)");
    say("the link stopped (exit " + std::to_string(rc) +
        (rc == 3 ? ": its watchdog found the connection stuck" : "") + "); starting it again");
    link_.reset();
    next_link_start_ = now + std::chrono::seconds(std::min(10, 1 + link_starts_ / 3));
  }
  if (now < next_link_start_) return;
  std::vector<std::string> argv = {"--patient",
                                   o_.patient,
                                   "--hospital",
                                   o_.hospital,
                                   "--hospital-port",
                                   std::to_string(o_.hospital_port),
                                   "--db",
                                   o_.db,
                                   "--wan-domain",
                                   std::to_string(o_.wan_domain),
                                   "--live-rate",
                                   num(o_.live_rate),
                                   "--watchdog",
                                   num(o_.watchdog),
                                   "--trickle",
                                   num(o_.trickle)};
  if (!o_.pki.empty()) argv.insert(argv.end(), {"--pki", o_.pki});
  if (!o_.security) argv.push_back("--no-security");
  if (!o_.wan_interface.empty()) argv.insert(argv.end(), {"--wan-interface", o_.wan_interface});
  link_ = spawn("home-link", argv);
  ++link_starts_;
}

bool Supervisor::wait(double s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (std::chrono::steady_clock::now() < end) {
    if (live::stop_requested() || std::chrono::steady_clock::now() >= end_) return false;
    keep_link();
    for (auto* c : {recorder_.get(), fusion_.get()})
      if (c && !c->running())
        throw std::runtime_error(c->name() + " stopped (exit " + std::to_string(c->exit_code()) + "; see " +
                                 o_.logs + "/" + c->name() + ".log)");
    std::this_thread::sleep_for(100ms);
  }
  return true;
}

bool Supervisor::simulated_session(int k) {
  const std::string dir = o_.logs + "/sim-" + std::to_string(k);
  live::Child sim("sim",
                  {bin("sim"), "--pattern", o_.simulate, "--duration", num(o_.session_duration + 2), "--seed",
                   std::to_string(o_.seed + k), "-o", dir},
                  o_.logs + "/sim.log");
  if (sim.wait(600s) != 0) throw std::runtime_error("armtrack sim failed (see " + o_.logs + "/sim.log)");
  say("session " + std::to_string(k + 1) + ": " + o_.simulate + " for " + num(o_.session_duration) + " s");
  // The feed opens the session itself, publishes the simulated IMU and detections in real time and
  // closes the session at the end.
  auto feed = spawn("live-feed",
                    {"--session", dir, "--patients", o_.patient, "--imu", "--detections", "--open-session",
                     "--duration", num(o_.session_duration), "--pattern", o_.simulate});
  while (feed->running())
    if (!wait(0.5)) return false;
  if (feed->exit_code() != 0)
    throw std::runtime_error("the simulated sensors failed (see " + o_.logs + "/live-feed.log)");
  return true;
}

bool Supervisor::real_sensors() {
  const std::string id = live::make_session_id(dds::now_ns());
  std::vector<std::string> open = {"start",     "--patient",     o_.patient, "--id",        id,
                                   "--subject", o_.subject_yaml, "--camera", o_.camera_yaml};
  sensors_.push_back(spawn("session", open));
  if (!o_.can.empty())
    sensors_.push_back(spawn("imu-node", {"--can", o_.can, "--patient", o_.patient, "--session", id}));
  if (!o_.camera.empty())
    sensors_.push_back(spawn("vision-node", {"--device", o_.camera, "--model", o_.colour_model, "--patient",
                                             o_.patient, "--session", id}));
  say("session " + id + " open with the real sensors; Ctrl-C ends it");
  while (wait(0.5)) {
  }
  for (auto it = sensors_.rbegin(); it != sensors_.rend(); ++it) (*it)->stop();  // the session closes last
  sensors_.clear();
  return !live::stop_requested();
}

std::string Supervisor::link_status() const {
  try {
    store::Database db(o_.db, store::OpenOptions::watcher());
    const auto sessions = db.list_sessions();
    const auto states = store::link_states(db);
    std::size_t sent = 0;
    for (const auto& s : sessions)
      if (auto it = states.find(s.key); it != states.end() && it->second.complete) ++sent;
    return std::to_string(sent) + " of " + std::to_string(sessions.size()) + " sessions at the hospital";
  } catch (const std::exception&) {
    return "no session stored yet";
  }
}

bool Supervisor::wait_sent() {
  say("waiting until the hospital has every session (" + link_status() + ")");
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.send_timeout);
  while (std::chrono::steady_clock::now() < end) {
    const std::string st = link_status();
    const auto of = st.find(" of ");
    if (of != std::string::npos && st.substr(0, of) == st.substr(of + 4, st.find(' ', of + 4) - of - 4)) {
      say("the hospital has every session (" + st + ")");
      return true;
    }
    if (!wait(0.5)) return false;
  }
  say("timed out: " + link_status());
  return false;
}

int Supervisor::run() {
  say("patient " + o_.patient + ", store " + o_.db + ", hospital " + o_.hospital + ":" +
      std::to_string(o_.hospital_port) + ", logs in " + o_.logs);
  recorder_ = spawn("recorder", {"--patient", o_.patient, "--db", o_.db});
  fusion_ = spawn("fusion-node", {"--patients", o_.patient});
  keep_link();
  if (!wait(1.0)) return 0;
  bool ok = true;
  if (o_.simulate.empty()) {
    ok = real_sensors();
  } else {
    for (int k = 0; o_.sessions == 0 || k < o_.sessions; ++k) {
      if (!simulated_session(k)) break;
      if ((o_.sessions == 0 || k + 1 < o_.sessions) && !wait(o_.session_gap)) break;
    }
  }
  std::this_thread::sleep_for(300ms);  // the fusion node's last states reach the recorder
  fusion_->stop();
  fusion_.reset();
  recorder_->stop(10s);  // it closes what is open and commits
  recorder_.reset();
  if (o_.exit_when_sent && !live::stop_requested())
    ok = wait_sent() && ok;
  else if (!live::stop_requested() && o_.duration > 0)
    wait(1e9);
  say("stopping (" + link_status() + ")");
  return ok ? 0 : 1;
}

}  // namespace armtrack::home
