// armtrack-home-link: the home's end of the link to the hospital (link/home_link.hpp), one process
// of its own beside the home's nodes. It waits until the hospital's port answers, then copies the
// home's store to the hospital and relays the live streams. When its watchdog finds the connection
// stuck it exits with status 3, and `armtrack home` starts it again (a new connection).
#include <armtrack/dds/clock.hpp>
#include <armtrack/link/home_link.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/link/pki.hpp>
#include <armtrack/link/probe.hpp>
#include <armtrack/link/security_notes.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/profiles.hpp>
#include <armtrack/store/database.hpp>

#include <cstdio>
#include <cstdlib>
#include <thread>

using namespace armtrack;
using namespace std::chrono_literals;

namespace {

constexpr int kExitStuck = 3;

void say(const std::string& line) {
  std::fprintf(stderr, "%s home-link: %s\n", link::clock_text(dds::now_ns()).c_str(), line.c_str());
  std::fflush(stderr);
}

double g_duration = 0.0;  // s; 0 = until SIGINT/SIGTERM

live::ParseStatus parse(int argc, char** argv, link::HomeLinkOptions& o) {
  live::Options opts("armtrack-home-link",
                     "The home's end of the link: the home's sessions to the hospital, live and complete.");
  double trickle_s = std::chrono::duration<double>(o.forward.trickle_period).count();
  opts.add("patient", o.patient, "the home's patient code");
  opts.add("hospital", o.hospital_host, "the hospital's address (name or IP)");
  opts.add("hospital-port", o.hospital_port, "the hospital's link port");
  opts.add("db", o.db, "the home's session store (empty: the per-user default)");
  opts.add("pki", o.wan.bundle, "the home's PKI bundle folder (armtrack pki enroll)");
  opts.add("security", o.wan.security, "DDS Security on the link (false: only to measure its cost)");
  opts.add("wan-domain", o.wan.domain, "DDS domain id of the link (as enrolled; not the local bus's)");
  opts.add("wan-interface", o.wan.interface,
           "network interface towards the hospital (empty: Cyclone's choice)");
  opts.add("lease", o.wan.lease_s, "s: a participant silent this long is gone");
  opts.add("live-rate", o.live_arm_rate_hz, "Hz: ArmState sent live at most this often (0: none)");
  opts.add("offline-after", o.offline_after_s, "s without the hospital's heartbeat: offline");
  opts.add("watchdog", o.watchdog_s,
           "s: silent this long after being online, or a write this long: start over");
  opts.add("trickle", trickle_s, "s: a running session's recorded rows go to the hospital this often");
  opts.add("duration", g_duration, "s to run; 0 = until SIGINT/SIGTERM");
  opts.add("trace", o.wan.trace, "Cyclone trace categories on the WAN domain (debugging)");
  opts.add("trace-file", o.wan.trace_file, "file for that trace");
  const auto st = opts.parse(argc, argv);
  if (st != live::ParseStatus::kRun) return st;
  if (!(trickle_s > 0.0 && trickle_s <= 60.0)) {
    std::fprintf(stderr, "armtrack-home-link: --trickle: expected seconds in (0, 60], got %g\n", trickle_s);
    return live::ParseStatus::kError;
  }
  o.forward.trickle_period = std::chrono::milliseconds(static_cast<std::int64_t>(trickle_s * 1000.0));
  if (!qos::valid_patient_code(o.patient)) {
    std::fprintf(stderr, "armtrack-home-link: --patient: expected [A-Za-z0-9_-]{1,64}, got '%s'\n",
                 o.patient.c_str());
    return live::ParseStatus::kError;
  }
  if (o.db.empty()) o.db = store::default_db_path().string();
  opts.print_effective();
  return st;
}

/// Waits until the hospital's port answers (or a stop); says so when it does not, every minute.
bool wait_for_hospital(const link::HomeLinkOptions& o) {
  std::string last;
  auto next_say = std::chrono::steady_clock::now();
  while (!live::stop_requested()) {
    const std::string why = link::tcp_probe(o.hospital_host, static_cast<int>(o.hospital_port), 2000ms);
    if (why.empty()) return true;
    if (why != last || std::chrono::steady_clock::now() >= next_say) {
      say("the hospital at " + o.hospital_host + ":" + std::to_string(o.hospital_port) +
          " does not answer (" + why + "); recording goes on, retrying every second");
      last = why;
      next_say = std::chrono::steady_clock::now() + 60s;
    }
    std::this_thread::sleep_for(1s);
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  link::HomeLinkOptions o;
  if (auto st = parse(argc, argv, o); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::install_stop_handler();
  link::SecurityNotes notes(say, o.wan.security ? o.wan.bundle : std::string());
  if (o.wan.security)
    if (const auto p = link::Bundle{o.wan.bundle}.problem(); !p.empty()) {
      say("cannot start the link: " + p);
      return 2;
    }
  if (o.wan.security) o.wan_partition = link::pki::wan_partition(link::pki::link_id_of(o.wan.bundle));
  if (!wait_for_hospital(o)) return 0;
  try {
    link::HomeLink home(o, say);
    say("connecting to the hospital at " + o.hospital_host + ":" + std::to_string(o.hospital_port) +
        (o.wan.security ? " (DDS Security, as " + notes.own_subject() + ")" : " (WITHOUT DDS Security)"));
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(g_duration);
    while (!live::stop_requested() && (g_duration <= 0 || std::chrono::steady_clock::now() < end)) {
      if (const auto stuck = home.poll(100ms)) {
        say("the connection is stuck (" + *stuck + "): starting over");
        std::fflush(stderr);
        std::_Exit(kExitStuck);  // Cyclone may still hold a thread in a TCP call: no destructors
      }
    }
    const auto st = home.status();
    say("stopped: " + std::to_string(st.forward.rows_sent) + " rows and " + std::to_string(st.live_sent) +
        " live samples sent, " + std::to_string(st.forward.outstanding) + " rows still to send");
  } catch (const std::exception& e) {
    say("cannot run the link: " + notes.explain(e.what()));
    return 1;
  }
  return 0;
}
