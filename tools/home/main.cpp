// armtrack home: everything a patient's home runs, each part its own process on the home's loopback
// bus, as `armtrack demo` runs them: the recorder into the home's store, the fusion node, the sensors
// (real: --camera/--can; or simulated sessions, --simulate PATTERN), and the link to the hospital
// (armtrack-home-link), which is started again whenever it stops (its watchdog ends it when the
// connection is stuck). Recording never waits on the link: while the hospital is unreachable the
// sessions are kept, and sent when it is back.
#include "supervisor.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/profiles.hpp>
#include <armtrack/store/database.hpp>

#include <cstdio>

using namespace armtrack;
using namespace armtrack::home;
using namespace std::chrono_literals;

namespace {

live::ParseStatus parse(int argc, char** argv, HomeOptions& o) {
  live::Options opts(
      "armtrack home",
      "A patient's home: its nodes and recorder (as `armtrack demo` runs them) and the link that "
      "sends every session to the hospital.");
  opts.add("patient", o.patient, "the home's patient code (as enrolled at the hospital)");
  opts.add("hospital", o.hospital, "the hospital's address (name or IP)");
  opts.add("hospital-port", o.hospital_port, "the hospital's link port");
  opts.add("pki", o.pki, "this home's PKI bundle (from armtrack pki enroll at the hospital)");
  opts.add("security", o.security, "DDS Security on the link (false: only to measure its cost)");
  opts.add("wan-domain", o.wan_domain, "DDS domain id of the link (as enrolled)");
  opts.add("wan-interface", o.wan_interface,
           "network interface towards the hospital (empty: Cyclone's choice)");
  opts.add("db", o.db, "the home's session store (empty: the per-user default)");
  opts.add("logs", o.logs, "folder of the processes' logs (empty: beside the store, home-logs/)");
  opts.add("live-rate", o.live_rate, "Hz: ArmState sent live to the hospital at most this often");
  opts.add("watchdog", o.watchdog, "s: a link silent this long after being online starts over");
  opts.add("trickle", o.trickle, "s: a running session's recorded rows go to the hospital this often");
  opts.add("simulate", o.simulate,
           "simulated sessions of this pattern (circle, reach, ...); empty: real sensors");
  opts.add("sessions", o.sessions, "simulated sessions to run (0: one after the other until Ctrl-C)");
  opts.add("session-duration", o.session_duration, "s of each simulated session");
  opts.add("session-gap", o.session_gap, "s between simulated sessions");
  opts.add("seed", o.seed, "simulator seed of the first session (+1 per session)");
  opts.add("camera", o.camera, "real camera (e.g. /dev/video0)");
  opts.add("can", o.can, "real CAN interface (e.g. can0)");
  opts.add("subject-yaml", o.subject_yaml, "with real sensors: the patient's subject.yaml");
  opts.add("camera-yaml", o.camera_yaml, "with --camera: camera.yaml (calibration)");
  opts.add("colour-model", o.colour_model, "with --camera: the band's colour model");
  opts.add("exit-when-sent", o.exit_when_sent,
           "after the simulated sessions, wait until the hospital has every session, then exit");
  opts.add("send-timeout", o.send_timeout, "s to wait for that (then exit 1)");
  opts.add("duration", o.duration, "s to run; 0 = until Ctrl-C (or the sessions are done and sent)");
  const auto st = opts.parse(argc, argv);
  if (st != live::ParseStatus::kRun) return st;
  if (!qos::valid_patient_code(o.patient)) {
    std::fprintf(stderr, "armtrack home: --patient: expected [A-Za-z0-9_-]{1,64}, got '%s'\n",
                 o.patient.c_str());
    return live::ParseStatus::kError;
  }
  if (o.db.empty()) o.db = store::default_db_path().string();
  if (o.logs.empty()) o.logs = (std::filesystem::path(o.db).parent_path() / "home-logs").string();
  if (o.simulate.empty() && o.camera.empty() && o.can.empty()) {
    std::fprintf(stderr, "armtrack home: give real sensors (--camera, --can) or --simulate PATTERN\n");
    return live::ParseStatus::kError;
  }
  opts.print_effective();
  return st;
}

}  // namespace

int main(int argc, char** argv) {
  HomeOptions o;
  if (auto st = parse(argc, argv, o); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::install_stop_handler();
  try {
    Supervisor s(o);
    return s.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s home: %s\n", link::clock_text(dds::now_ns()).c_str(), e.what());
    return 1;
  }
}
