#include "commands.hpp"

#include <armtrack/io/session_folder.hpp>
#include <armtrack/store/export.hpp>
#include <armtrack/store/import.hpp>
#include <armtrack/store/mcap.hpp>
#include <armtrack/store/metrics.hpp>
#include <armtrack/store/refusion.hpp>
#include <armtrack/store/replication.hpp>
#include <armtrack/store/report.hpp>
#include <armtrack/store/session_writer.hpp>
#include <armtrack/version.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <cstdio>
#include <ctime>
#include <iostream>

namespace armtrack::sessions_tool {
using namespace armtrack::store;

namespace {

std::string date_of(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

double duration_s(const SessionRow& s) {
  const std::int64_t end = s.meta.t_end_ns > 0 ? s.meta.t_end_ns : s.t_last_sample_ns;
  return end > s.meta.t_start_ns ? static_cast<double>(end - s.meta.t_start_ns) * 1e-9 : 0.0;
}

SessionRow find(const Database& db, const std::string& id) {
  auto s = db.find_session(id);
  if (!s)
    throw StoreError("no session '" + id + "' in " + db.path().string() + " (see 'armtrack sessions list')");
  return *s;
}

}  // namespace

// Where a session's copy stands, for a store that takes part in the home-to-hospital link: at the
// hospital whether its copy is complete (checked identical) or still catching up, at a home whether
// the hospital has it.
std::string link_text(const std::map<SessionKey, LinkState>& states, SessionKey key, bool inbound_store) {
  const auto it = states.find(key);
  if (it == states.end()) return inbound_store ? "-" : "to send";
  const LinkState& l = it->second;
  if (!l.inbound) return "at the hospital";
  if (l.complete) return "complete";
  if (l.outstanding <= 0) return "catching up";
  std::string t = "catching up (";
  return t.append(std::to_string(l.outstanding)).append(" to come)");
}

int cmd_list(Database& db) {
  const auto sessions = db.list_sessions();
  const bool recording = RecorderLock::held_by_other(db.path());
  const auto links = link_states(db);
  const bool inbound =
      std::any_of(links.begin(), links.end(), [](const auto& l) { return l.second.inbound; });
  std::printf("%-5s %-12s %-24s %-19s %9s  %-10s %-12s%s\n", "ID", "PATIENT", "SESSION", "START (UTC)",
              "DURATION", "PATTERN", "STATUS",
              links.empty() ? ""
              : inbound     ? " COPY FROM HOME"
                            : " LINK");
  for (const auto& s : sessions) {
    std::string status = to_string(s.status);
    if (s.status == SessionStatus::kOpen && recording) status = "recording";
    if (s.meta.playback) status += " (playback)";
    std::string link;
    if (!links.empty()) link.append(" ").append(link_text(links, s.key, inbound));
    std::printf("%-5lld %-12s %-24s %-19s %8.1fs  %-10s %-12s%s\n", static_cast<long long>(s.key),
                s.meta.patient_id.c_str(), s.meta.session_id.c_str(), date_of(s.meta.t_start_ns).c_str(),
                duration_s(s), s.meta.pattern.empty() ? "-" : s.meta.pattern.c_str(), status.c_str(),
                link.c_str());
  }
  std::printf("%zu session(s) in %s\n", sessions.size(), db.path().c_str());
  return 0;
}

int cmd_info(Database& db, const Args& a) {
  const auto s = find(db, a.id);
  const auto& m = s.meta;
  std::printf("session %lld: patient %s, session %s\n", static_cast<long long>(s.key), m.patient_id.c_str(),
              m.session_id.c_str());
  std::printf("  start %s UTC, duration %.1f s, %s, pattern %s\n", date_of(m.t_start_ns).c_str(),
              duration_s(s), to_string(s.status), m.pattern.empty() ? "-" : m.pattern.c_str());
  std::printf("  opened by armtrack %s, recorded by armtrack %s%s\n", m.software_version.c_str(),
              s.recorder_version.c_str(), m.playback ? " (a playback)" : "");
  std::printf("  subject: upper arm %.3f m, forearm %.3f m, IMU on the %s, %s arm\n",
              m.subject.upper_arm_length, m.subject.forearm_length,
              m.subject.imu_segment == est::ImuSegment::kUpperArm ? "upper arm" : "forearm",
              m.subject.side == est::Side::kLeft ? "left" : "right");
  std::printf("  camera %u: %dx%d, fx %.1f px\n", m.camera_id, m.camera.image_width, m.camera.image_height,
              m.camera.K(0, 0));
  std::printf("  %-22s %9s %9s %10s %6s\n", "TOPIC", "SAMPLES", "RATE Hz", "MAX GAP s", "GAPS");
  for (const auto& t : db.topic_stats(s.key))
    std::printf("  %-22s %9lld %9.2f %10.3f %6lld\n", t.topic.c_str(), static_cast<long long>(t.count),
                t.rate_hz, t.max_gap_s, static_cast<long long>(t.gaps));
  for (const auto& t : db.tracks(s.key))
    std::printf("  track %-14s method %-16s %lld states %s\n", t.name.c_str(), t.method.c_str(),
                static_cast<long long>(t.samples), t.settings.c_str());
  return 0;
}

int cmd_export(Database& db, const Args& a, bool damaged) {
  const auto format = parse_export_format(a.format);
  if (!format) {
    std::fprintf(stderr,
                 "armtrack sessions export: --format expected folder, csv, trc, mot, c3d or mcap, "
                 "got '%s'\n",
                 a.format.c_str());
    return 2;
  }
  if (a.out.empty()) {
    std::fprintf(stderr, "armtrack sessions export: -o PATH is required\n");
    return 2;
  }
  const auto s = find(db, a.id);
  if (damaged) {
    if (*format == ExportFormat::kMcap) {
      std::fprintf(stderr,
                   "armtrack sessions export: the store is damaged: export the session as a folder "
                   "(--format folder), which recovers what can still be read\n");
      return 1;
    }
    SalvageReport lost;
    const auto data = salvage_session(db, s.key, a.track, &lost);
    std::fprintf(
        stderr,
        "armtrack sessions export: the store is damaged: exporting what could be read "
        "(%zu IMU samples, %zu detections, %zu arm states; %zu rows of the store, of this session or "
        "others, were on damaged pages)\n",
        data.imu.size(), data.detections.size(), data.states.size(), lost.total());
    export_session(data, *format, a.out);
    std::printf(
        "exported session %lld (%zu IMU samples, %zu detections, %zu arm states of track '%s') as %s to %s\n",
        static_cast<long long>(s.key), data.imu.size(), data.detections.size(), data.states.size(),
        data.track.c_str(), a.format.c_str(), a.out.c_str());
    return 0;
  }
  const auto data = export_session(db, s.key, *format, a.out, a.track);
  if (*format == ExportFormat::kMcap) {
    std::size_t states = 0;
    std::string names;
    for (const auto& t : data.tracks)
      states += t.states.size(), names += (names.empty() ? "" : ", ") + t.row.name;
    std::printf(
        "exported session %lld (%zu IMU samples, %zu detections, %zu arm states in %zu track(s): %s, %zu "
        "node "
        "health reports) as mcap to %s\n",
        static_cast<long long>(s.key), data.imu.size(), data.detections.size(), states, data.tracks.size(),
        names.empty() ? "none" : names.c_str(), data.health.size(), a.out.c_str());
    return 0;
  }
  std::printf(
      "exported session %lld (%zu IMU samples, %zu detections, %zu arm states of track '%s') "
      "as %s to %s\n",
      static_cast<long long>(s.key), data.imu.size(), data.detections.size(), data.states.size(),
      data.track.c_str(), a.format.c_str(), a.out.c_str());
  return 0;
}

int cmd_report(Database& db, const Args& a) {
  if (a.out.empty() && a.json.empty()) {
    std::fprintf(stderr, "armtrack sessions report: -o report.html and/or --json FILE is required\n");
    return 2;
  }
  const auto s = find(db, a.id);
  std::string track = a.track;
  if (track.empty()) {
    std::optional<RefusionResult> made;
    std::string why_not;
    track = report_track(db, s.key, &made, &why_not);
    if (made)
      std::printf(
          "session %lld: fused again with the offline smoother for the report (track '%s', %zu states in "
          "%.1f s); the live estimate is --track live\n",
          static_cast<long long>(s.key), made->track_name.c_str(), made->states, made->seconds);
    if (!why_not.empty())
      std::fprintf(stderr,
                   "armtrack sessions report: could not smooth the session (%s); reporting track '%s'\n",
                   why_not.c_str(), track.c_str());
  }
  const auto data = load_session(db, s.key, track);
  const auto metrics = compute_metrics(data.states);
  const auto quality = data_quality(data.states, data.detections, data.imu);
  if (!a.out.empty()) write_text_file(a.out, report_html(data, metrics, quality));
  if (!a.json.empty()) write_text_file(a.json, metrics_json(data, metrics, quality));
  std::printf(
      "session %lld: elbow ROM %.0f deg, shoulder elevation range %.0f deg, %zu repetitions, "
      "SPARC %.2f, LDLJ %.1f%s%s%s%s\n",
      static_cast<long long>(s.key), metrics.session.elbow_flexion_rom_deg,
      metrics.session.shoulder_elevation_range_deg, metrics.repetitions.size(), metrics.session.sparc,
      metrics.session.ldlj, a.out.empty() ? "" : "; report ", a.out.c_str(), a.json.empty() ? "" : "; JSON ",
      a.json.c_str());
  return 0;
}

int cmd_delete(Database& db, const Args& a) {
  const auto s = find(db, a.id);
  if (!a.yes) {
    std::fprintf(stderr,
                 "delete session %lld (patient %s, %s, %.1f s)? type 'yes': ", static_cast<long long>(s.key),
                 s.meta.patient_id.c_str(), s.meta.session_id.c_str(), duration_s(s));
    std::string answer;
    if (!std::getline(std::cin, answer) || answer != "yes") {
      std::fprintf(stderr, "not deleted\n");
      return 1;
    }
  }
  db.delete_session(s.key);
  std::printf("deleted session %lld\n", static_cast<long long>(s.key));
  return 0;
}

int cmd_refuse(Database& db, const Args& a) {
  RefusionOptions o;
  if (!a.method.empty()) {
    o.method = parse_method(a.method);
    if (!o.method) {
      std::fprintf(stderr,
                   "armtrack sessions refuse: --method expected deterministic, inertial, ekf "
                   "or ekf-lm, got '%s'\n",
                   a.method.c_str());
      return 2;
    }
  }
  o.smooth = a.smooth;
  o.name = a.track;
  const auto s = find(db, a.id);
  const auto r = refuse_session(db, s.key, o);
  std::printf("session %lld: new track '%s' (%s), %zu states in %.2f s\n", static_cast<long long>(s.key),
              r.track_name.c_str(), r.method.c_str(), r.states, r.seconds);
  return 0;
}

// An MCAP file exported by armtrack: the session as it was (same rows, same ids).
int import_mcap_file(const std::filesystem::path& db_path, const Args& a) {
  if (!a.patient.empty() || !a.pattern.empty())
    std::fprintf(stderr,
                 "armtrack sessions import: --patient and --pattern are ignored for an MCAP file (it "
                 "names its own)\n");
  OpenOptions o;
  Database db(db_path, o);
  const auto r = import_mcap(db, a.id);
  std::printf(
      "imported %s as session %lld (patient %s, session %s, %s): %zu IMU samples, %zu detections, %zu arm "
      "states in %zu track(s), %zu node health reports\n",
      a.id.c_str(), static_cast<long long>(r.key), r.session.meta.patient_id.c_str(),
      r.session.meta.session_id.c_str(), to_string(r.session.status), r.imu, r.detections, r.states, r.tracks,
      r.health);
  return 0;
}

// An offline session folder into the store (store::import_session_folder); an MCAP file (not a
// folder) as it was exported.
int cmd_import(const std::filesystem::path& db_path, const Args& a) {
  if (!std::filesystem::is_directory(a.id) && std::filesystem::exists(a.id))
    return import_mcap_file(db_path, a);
  ImportOptions o;
  if (!a.patient.empty()) o.patient_id = a.patient;
  o.pattern = a.pattern;
  o.software_version = kVersion;
  const auto r = import_session_folder(db_path, a.id, o);
  std::printf("imported %s as session %lld: %zu IMU samples, %zu detections, %zu arm states\n", a.id.c_str(),
              static_cast<long long>(r.key), r.imu, r.detections, r.states);
  return 0;
}

}  // namespace armtrack::sessions_tool
