// armtrack hospital: the hospital's end of the link for every enrolled patient (link/hospital_link.hpp)
// behind the guard (link/guard.hpp), which alone faces the network on one port. Sessions arrive into
// the hospital's store; the live streams and the link's state are on the hospital's own bus (as at
// home: `armtrack monitor --site hospital`, the portal). A change of the PKI (a home enrolled or
// revoked) restarts the link within seconds.
#include "bind_loopback.hpp"
#include "status.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/link/guard.hpp>
#include <armtrack/link/hospital_link.hpp>
#include <armtrack/link/pki.hpp>
#include <armtrack/link/security_notes.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/profiles.hpp>
#include <armtrack/store/database.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

using namespace armtrack;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

void say(const std::string& line) {
  std::fprintf(stderr, "%s hospital: %s\n", link::clock_text(dds::now_ns()).c_str(), line.c_str());
  std::fflush(stderr);
}

struct HospitalOptions {
  link::HospitalLinkOptions link;
  link::GuardOptions guard;
  std::string pki;          // the hospital's PKI folder (armtrack pki init)
  std::string patients;     // without a PKI folder: the patient codes served
  bool use_guard = true;    // false: Cyclone's listener faces the network (measurements only)
  std::string status_file;  // JSON status, rewritten every second
  double duration = 0.0;    // s; 0 = until Ctrl-C
};

live::ParseStatus parse(int argc, char** argv, HospitalOptions& o) {
  live::Options opts(
      "armtrack hospital",
      "The hospital's end of the link: every enrolled home's sessions into the hospital's store, "
      "their live streams and the link's state on the hospital's bus.");
  opts.add("pki", o.pki, "the hospital's PKI folder (armtrack pki init): its bundle and the enrolled homes");
  opts.add("patients", o.patients, "patients served, comma-separated (default: the PKI's enrolled homes)");
  opts.add("db", o.link.db, "the hospital's session store (empty: the per-user default)");
  opts.add("listen", o.guard.listen_host, "address the homes connect to");
  opts.add("port", o.guard.port, "the hospital's one public port (the guard)");
  opts.add("dds-port", o.link.dds_port, "Cyclone's own TCP port, on 127.0.0.1 only, behind the guard");
  opts.add("guard", o.use_guard,
           "the guard in front of Cyclone (false: Cyclone faces the network: measurements only)");
  opts.add("security", o.link.wan.security, "DDS Security on the link (false: only to measure its cost)");
  opts.add("wan-domain", o.link.wan.domain, "DDS domain id of the link (as in the PKI's governance)");
  opts.add("lease", o.link.wan.lease_s, "s: a home silent this long is gone (DDS)");
  opts.add("commit-interval", o.link.commit_interval_s, "s: rows wait at most this long for their commit");
  opts.add("offline-after", o.link.monitor.offline_after_s, "s: a home not heard from this long is offline");
  opts.add("catching-up-rows", o.link.monitor.catching_up_rows,
           "samples outstanding beyond which a connected home is said to be catching up");
  opts.add("max-kbit-per-patient", o.link.max_kbit_per_patient,
           "kbit/s of backfill a home may send (beyond: dropped, sent again); 0 = no limit");
  opts.add("max-live-per-patient", o.link.max_live_per_patient,
           "live samples per second a home may send (beyond: dropped); 0 = no limit");
  opts.add("max-connections", o.guard.max_connections, "guard: open connections at most");
  opts.add("max-per-address", o.guard.max_per_address, "guard: connections from one address at most");
  opts.add("status-file", o.status_file, "write each patient's link state as JSON here every second");
  opts.add("delay-log", o.link.delay_log, "write every live ArmState's delay to this CSV (analysis)");
  opts.add("duration", o.duration, "s to run; 0 = until Ctrl-C");
  opts.add("trace", o.link.wan.trace, "Cyclone trace categories on the WAN domain (debugging)");
  opts.add("trace-file", o.link.wan.trace_file, "file for that trace");
  const auto st = opts.parse(argc, argv);
  if (st != live::ParseStatus::kRun) return st;
  if (o.link.db.empty()) o.link.db = store::default_db_path().string();
  if (!o.pki.empty()) o.link.wan.bundle = o.pki + "/hospital";
  if (o.link.wan.security && o.pki.empty()) {
    std::fprintf(stderr, "armtrack hospital: DDS Security needs --pki DIR (armtrack pki init --dir DIR)\n");
    return live::ParseStatus::kError;
  }
  if (!o.use_guard) o.link.dds_port = o.guard.port;
  o.guard.backend_port = o.link.dds_port;
  opts.print_effective();
  return st;
}

std::vector<link::EnrolledHome> patients_of(const HospitalOptions& o) {
  std::vector<link::EnrolledHome> out;
  const auto wanted = live::split_list(o.patients);
  auto asked = [&](const std::string& p) {
    return wanted.empty() || std::find(wanted.begin(), wanted.end(), p) != wanted.end();
  };
  if (o.pki.empty() || !o.link.wan.security) {
    for (const auto& p : wanted) out.push_back({p, qos::patient_partition(p), ""});
    return out;
  }
  for (const auto& e : link::pki::list(o.pki))
    if (!e.revoked && asked(e.patient))
      out.push_back({e.patient, link::pki::wan_partition(e.link_id), e.subject});
  return out;
}

/// What in the PKI folder makes the link start over when it changes: the enrolled homes, the CRL.
std::string pki_state(const HospitalOptions& o) {
  std::string s;
  for (const auto& p : patients_of(o)) s += p.patient + ",";
  std::error_code ec;
  if (!o.pki.empty())
    s += std::to_string(fs::last_write_time(o.pki + "/hospital/crl.pem", ec).time_since_epoch().count());
  return s;
}

std::string guard_json(const link::Guard* g) {
  if (!g) return "{}";
  const auto s = g->stats();
  return nlohmann::json{{"accepted", s.accepted},
                        {"refused", s.refused},
                        {"open", s.open},
                        {"closed_not_dds", s.closed_not_dds},
                        {"closed_slow", s.closed_slow},
                        {"closed_idle", s.closed_idle},
                        {"closed_overflow", s.closed_overflow},
                        {"messages", s.messages},
                        {"bytes_in", s.bytes_in},
                        {"bytes_out", s.bytes_out}}
      .dump();
}

int run(HospitalOptions& o) {
  link::SecurityNotes notes(say, o.link.wan.security ? o.link.wan.bundle : std::string());
  if (o.link.wan.security)
    if (const auto p = link::Bundle{o.link.wan.bundle}.problem(); !p.empty())
      return say("cannot start: " + p), 2;
  hospital::bind_loopback_only(o.use_guard ? static_cast<int>(o.link.dds_port) : 0);
  std::unique_ptr<link::Guard> guard;
  if (o.use_guard) guard = std::make_unique<link::Guard>(o.guard, say);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration);
  while (!live::stop_requested()) {
    o.link.patients = patients_of(o);
    const std::string state = pki_state(o);
    link::HospitalLink hospital(o.link, say);
    if (o.use_guard && hospital::listens_beyond_loopback(static_cast<int>(o.link.dds_port)))
      return say("refusing to run: Cyclone's own listener on port " + std::to_string(o.link.dds_port) +
                 " can be reached from the network, past the guard"),
             1;
    std::string list;
    for (const auto& p : o.link.patients) list += (list.empty() ? "" : ", ") + p.patient;
    say("serving " + std::to_string(o.link.patients.size()) + " patient(s) [" + list + "] on " +
        o.guard.listen_host + ":" + std::to_string(o.guard.port) +
        (o.use_guard ? " (guarded)" : " (NO guard)") + ", store " + o.link.db +
        (o.link.wan.security ? ", DDS Security as " + notes.own_subject() : ", NO DDS Security"));
    auto next_check = std::chrono::steady_clock::now();
    while (!live::stop_requested() && (o.duration <= 0 || std::chrono::steady_clock::now() < end)) {
      hospital.poll(50ms);
      if (std::chrono::steady_clock::now() < next_check) continue;
      next_check = std::chrono::steady_clock::now() + 1s;
      if (!o.status_file.empty())
        hospital::write_status(o.status_file, hospital.epoch(), hospital.snapshot(), guard_json(guard.get()));
      if (pki_state(o) != state) {
        say("the PKI changed (a home enrolled or revoked): restarting the link");
        break;
      }
    }
    if (o.duration > 0 && std::chrono::steady_clock::now() >= end) break;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  HospitalOptions o;
  if (auto st = parse(argc, argv, o); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::install_stop_handler();
  try {
    return run(o);
  } catch (const std::exception& e) {
    say(std::string("cannot run: ") + e.what());
    return 1;
  }
}
