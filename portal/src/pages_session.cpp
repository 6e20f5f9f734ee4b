// One session: the report (metrics, plots), the 3D replay and its data, the downloads.
#include <armtrack/store/metrics.hpp>
#include <armtrack/store/report.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>

#include "html.hpp"

namespace armtrack::portal::detail {

namespace {

/// The store's session status in a clinician's words.
std::string recording_text(const std::string& status) {
  if (status == "complete") return "recording complete";
  if (status == "open") return "still recording";
  if (status == "interrupted")
    return "<span class=\"warn\">recording interrupted: the recorder stopped early</span>";
  if (status == "incomplete")
    return "<span class=\"warn\">recording incomplete: some measurements were lost while recording</span>";
  return "recording " + esc(status);
}

std::string session_url(const Ctx& c) {
  return "/patients/" + url_part(c.target.patient) + "/sessions/" + url_part(c.target.session);
}

const char* format_label(const std::string& f) {
  if (f == "csv") return "CSV: one row per arm state (times, positions, joint angles)";
  if (f == "trc") return "OpenSim TRC: shoulder, elbow and wrist markers (mm)";
  if (f == "mot") return "OpenSim MOT: joint angles (degrees)";
  if (f == "c3d") return "C3D: markers for biomechanics software";
  if (f == "mcap") return "MCAP: every stream, for Foxglove or Lichtblick";
  if (f == "folder") return "Session folder (tar): raw IMU, detections, calibration, arm states";
  return "";
}

// The track a session's pages use: the one the index's metrics came from, else the newest.
std::optional<store::TrackRow> track_of(const store::Database& db, const SessionSummary& s) {
  if (!s.track.empty())
    if (auto t = db.track(s.store_key, s.track)) return t;
  return db.track(s.store_key, "");
}

// Angles over the session, at most ~1500 points (every n-th state), for the plot.
nlohmann::json series(const std::vector<store::ArmStateRecord>& states, std::int64_t t0) {
  const std::size_t step = std::max<std::size_t>(1, states.size() / 1500);
  nlohmann::json t = nlohmann::json::array(), flex = t, elev = t, plane = t, rot = t;
  auto r2 = [](double v) {
    return std::isfinite(v) ? nlohmann::json(std::round(v * 100) / 100) : nlohmann::json();
  };
  for (std::size_t i = 0; i < states.size(); i += step) {
    const auto& s = states[i];
    t.push_back(std::round(static_cast<double>(s.t_meas_ns - t0) * 1e-6) / 1000);
    flex.push_back(r2(s.elbow_flexion_deg));
    elev.push_back(r2(s.shoulder_elevation_deg));
    plane.push_back(r2(s.shoulder_plane_deg));
    rot.push_back(r2(s.shoulder_rotation_deg));
  }
  return {{"t", t}, {"flexion", flex}, {"elevation", elev}, {"plane", plane}, {"rotation", rot}};
}

std::string card(const std::string& v, const std::string& label) {
  return "<div class=\"card\"><div class=\"v\">" + v + "</div><div class=\"l\">" + label + "</div></div>";
}

std::string replay_section(double duration) {
  return "<section aria-labelledby=\"replay-h\"><h2 id=\"replay-h\">Replay of the movement</h2>\n"
         "<div class=\"viewer\"><canvas id=\"arm-view\" role=\"img\" aria-label=\"3D view of the arm: "
         "shoulder, "
         "elbow and wrist, seen from in front of the patient. Drag to turn.\"></canvas>\n"
         "<dl class=\"readout\"><dt>Elbow flexion</dt><dd id=\"r-flexion\">\xE2\x80\x93</dd><dt>Shoulder "
         "elevation</dt>"
         "<dd id=\"r-elevation\">\xE2\x80\x93</dd><dt>Plane of elevation</dt><dd "
         "id=\"r-plane\">\xE2\x80\x93</dd>"
         "<dt>Shoulder rotation</dt><dd id=\"r-rotation\">\xE2\x80\x93</dd><dt>Tracking</dt><dd "
         "id=\"r-mode\">"
         "\xE2\x80\x93</dd></dl></div>\n<div class=\"controls\"><button id=\"play\" "
         "type=\"button\">Play</button>"
         "<label for=\"seek\">Position</label><input id=\"seek\" type=\"range\" min=\"0\" max=\"" +
         num("%.2f", duration) + "\" step=\"0.01\" value=\"0\"><output id=\"time\" for=\"seek\">0.0 s / " +
         num("%.1f s", duration) +
         "</output><label for=\"speed\">Speed</label><select id=\"speed\"><option "
         "value=\"0.5\">0.5\xC3\x97</option>"
         "<option value=\"1\" selected>1\xC3\x97</option><option value=\"1.5\">1.5\xC3\x97</option>"
         "<option value=\"2\">2\xC3\x97</option></select><span id=\"replay-status\" class=\"note\" "
         "role=\"status\">"
         "</span></div>\n</section>\n";
}

std::string downloads(const Ctx& c) {
  std::string h = "<h2>Downloads</h2>\n<ul class=\"downloads\">";
  for (const auto& f : export_formats())
    h += "<li><a href=\"" + session_url(c) + "/export/" + f + "\" download>" +
         esc(f == "folder" ? "tar" : f) + "</a> \xE2\x80\x93 " + format_label(f) + "</li>";
  h += "<li><a href=\"" + session_url(c) +
       "/report.html\">report</a> \xE2\x80\x93 the physiotherapist's report "
       "(HTML, to print or keep)</li></ul>\n<p class=\"note\">Downloads answer range requests, so a viewer "
       "can "
       "open a large file by its address without fetching it whole.</p>\n";
  return h;
}

}  // namespace

Response session_page(Ctx& c) {
  const auto s = *c.app.index().session(c.target.patient, c.target.session);
  store::SessionRow row;
  std::string track_name;
  std::vector<store::ArmStateRecord> states;
  c.app.store().read([&](const store::Database& db) {
    row = db.session(s.store_key).value_or(store::SessionRow{});
    if (const auto t = track_of(db, s)) {
      track_name = t->name;
      states = db.arm_states(t->id);
    }
  });
  const std::int64_t t0 = s.t_start_ns;
  const double duration =
      states.empty() ? s.duration_s : static_cast<double>(states.back().t_meas_ns - t0) * 1e-9;
  const auto& f = row.meta.subject.forward_W;
  const auto& sh = row.meta.subject.p_shoulder_W;
  const nlohmann::json data = {{"replay", session_url(c) + "/replay"},
                               {"duration", duration},
                               {"track", track_name},
                               {"forward", {f.x(), f.y(), f.z()}},
                               {"shoulder", {sh.x(), sh.y(), sh.z()}},
                               {"series", series(states, t0)}};
  std::string b = "<p class=\"crumbs\"><a href=\"/patients/" + url_part(c.target.patient) + "\">Patient " +
                  esc(c.target.patient) + "</a></p>\n<h1>Session of " + when(s.t_start_ns) +
                  "</h1>\n<p class=\"sub\">" + esc(s.pattern.empty() ? "exercise not stated" : s.pattern) +
                  " &middot; " + duration_text(s.duration_s) + " &middot; " + recording_text(s.status) +
                  " &middot; positions from the <b>" + esc(track_name.empty() ? "no" : track_name) +
                  "</b> track" +
                  (track_name == "smoothed" ? " (the offline smoother)"
                   : track_name.empty()     ? ""
                                            : " (not smoothed: see the patient's store)") +
                  "</p>\n";
  if (s.has_metrics) {
    b += "<div class=\"cards\">" + card(num("%.0f\xC2\xB0", s.elbow_rom_deg), "elbow range of motion") +
         card(num("%.0f\xC2\xB0", s.elbow_max_deg), "peak elbow flexion") +
         card(num("%.0f\xC2\xB0", s.shoulder_range_deg), "shoulder elevation range") +
         card(std::to_string(s.repetitions), "repetitions found") +
         card(num("%.2f", s.sparc), "smoothness (SPARC)") + card(num("%.1f", s.ldlj), "smoothness (LDLJ)") +
         card(num("%.2f m", s.wrist_path_m), "wrist path") +
         card(num("%.2f m/s", s.peak_speed_mps), "peak wrist speed") +
         card(num("%.0f %%", 100 * s.fraction_occluded) + " / " + num("%.0f %%", 100 * s.fraction_inertial),
              "occluded / sensor only") +
         "</div>\n";
  } else {
    b += "<p class=\"note\">The figures of this session are not computed yet.</p>\n";
  }
  b += replay_section(duration);
  b += "<h2>Joint angles over the session</h2>\n<figure><figcaption id=\"cap-angles\">Joint angles (degrees) "
       "against "
       "time (s)</figcaption><div class=\"chart wide\" id=\"chart-angles\" role=\"img\" "
       "aria-labelledby=\"cap-angles\">"
       "</div></figure>\n" +
       data_block("session-data", data.dump()) + downloads(c);
  c.audit("view", "ok");
  return html_response(200, layout(c, {"Session " + day(s.t_start_ns), "patients", b, {"session.js"}}));
}

Response replay_chunk(Ctx& c) {
  const auto s = *c.app.index().session(c.target.patient, c.target.session);
  auto seconds = [&](const char* k, double def) {
    const auto* v = c.query.get(k);
    if (!v) return def;
    try {
      const double d = std::stod(*v);
      return std::isfinite(d) ? d : def;
    } catch (const std::exception&) {
      return def;
    }
  };
  const double from = std::max(0.0, seconds("from", 0.0));
  const double to = std::min(seconds("to", from + 10.0), from + 60.0);  // at most a minute per request
  std::vector<store::ArmStateRecord> states;
  c.app.store().read([&](const store::Database& db) {
    if (const auto t = track_of(db, s))
      states = db.arm_states(t->id, s.t_start_ns + static_cast<std::int64_t>(from * 1e9),
                             s.t_start_ns + static_cast<std::int64_t>(to * 1e9));
  });
  // 16 little-endian float32 per state: t (s), shoulder xyz, elbow xyz, wrist xyz (m, world, z up),
  // flexion, elevation, plane, rotation (deg), flags, 0.
  std::string body(states.size() * 16 * sizeof(float), '\0');
  float* out = reinterpret_cast<float*>(body.data());
  for (const auto& st : states) {
    const double v[16] = {static_cast<double>(st.t_meas_ns - s.t_start_ns) * 1e-9,
                          st.p_shoulder_W[0],
                          st.p_shoulder_W[1],
                          st.p_shoulder_W[2],
                          st.p_elbow_W[0],
                          st.p_elbow_W[1],
                          st.p_elbow_W[2],
                          st.p_wrist_W[0],
                          st.p_wrist_W[1],
                          st.p_wrist_W[2],
                          st.elbow_flexion_deg,
                          st.shoulder_elevation_deg,
                          st.shoulder_plane_deg,
                          st.shoulder_rotation_deg,
                          static_cast<double>(st.flags),
                          0.0};
    for (double x : v) *out++ = static_cast<float>(x);
  }
  c.app.audit_once(c.who->session.token_hash + c.target.session, c.user(), c.target.patient, c.target.session,
                   "replay", c.address());
  Response r;
  r.body = std::move(body);
  r.set("Content-Type", "application/octet-stream");
  return r;
}

Response export_download(Ctx& c) {
  const auto& format = c.params.at("format");
  const auto formats = export_formats();
  if (std::find(formats.begin(), formats.end(), format) == formats.end()) return not_found();
  const auto s = *c.app.index().session(c.target.patient, c.target.session);
  const auto file = c.app.store().export_file(s.store_key, s.track, format, s.t_last_sample_ns);
  const auto size = std::filesystem::file_size(file);
  std::string etag = "\"";  // built with += : GCC 12 misreads a + chain that starts with "\"" (-Wrestrict)
  etag += std::to_string(s.store_key) + "-" + std::to_string(s.t_last_sample_ns) + "-" + format + "\"";
  Response r;
  r.file = file;
  r.file_length = size;
  r.set("Content-Type", export_media_type(format));
  r.set("Accept-Ranges", "bytes");
  r.set("ETag", etag);
  r.set("Content-Disposition", "attachment; filename=\"" + c.target.patient + "-" + c.target.session + "." +
                                   export_extension(format) + "\"");
  const auto* range = c.req.header("range");
  const auto* if_range = c.req.header("if-range");
  if (range && (!if_range || *if_range == etag)) {
    const auto rr = parse_range(*range, size);
    if (rr.status == RangeStatus::kUnsatisfiable) {
      auto bad = text_response(416, "The requested range is outside the file.");
      bad.set("Content-Range", "bytes */" + std::to_string(size));
      return bad;
    }
    if (rr.status == RangeStatus::kSatisfiable) {
      r.status = 206;
      r.file_offset = rr.range.first;
      r.file_length = rr.range.length();
      r.set("Content-Range", "bytes " + std::to_string(rr.range.first) + "-" + std::to_string(rr.range.last) +
                                 "/" + std::to_string(size));
    }
  }
  c.app.audit_once(c.who->session.token_hash + c.target.session + format, c.user(), c.target.patient,
                   c.target.session, "export " + format, c.address());
  return r;
}

Response report_download(Ctx& c) {
  const auto s = *c.app.index().session(c.target.patient, c.target.session);
  store::SessionData data;
  c.app.store().read([&](const store::Database& db) {
    const auto t = track_of(db, s);
    data = store::load_session(db, s.store_key, t ? t->name : "");
  });
  const auto metrics = store::compute_metrics(data.states);
  const auto quality = store::data_quality(data.states, data.detections, data.imu);
  auto r = html_response(200, store::report_html(data, metrics, quality));
  // The report is self-contained: inline CSS and SVG, no script at all.
  r.set("Content-Security-Policy",
        "default-src 'none'; style-src 'unsafe-inline'; img-src data:; frame-ancestors 'none'");
  r.set("Content-Disposition",
        "inline; filename=\"" + c.target.patient + "-" + c.target.session + "-report.html\"");
  c.audit("export report", "ok");
  return r;
}

}  // namespace armtrack::portal::detail
