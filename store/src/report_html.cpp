// The physiotherapist's report page.
#include <armtrack/store/report.hpp>
#include <armtrack/version.hpp>

#include <cmath>
#include <cstdio>
#include <ctime>

#include "svg_plot.hpp"

namespace armtrack::store {

std::string html_escape(std::string_view text) {
  std::string o;
  o.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

namespace {

constexpr const char* kStyle = R"css(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:#1d2733;max-width:940px;
margin:24px auto;padding:0 16px;line-height:1.45}
h1{font-size:1.6em;margin:0 0 4px}h2{font-size:1.2em;margin:28px 0 8px;border-bottom:2px solid #e3e8ee;
padding-bottom:4px}.sub{color:#5b6b7c;margin:0 0 16px}
.cards{display:grid;grid-template-columns:repeat(3,1fr);gap:10px}.card{background:#f4f7fa;
border-radius:8px;padding:10px 12px}.card .v{font-size:1.5em;font-weight:600}.card .l{color:#5b6b7c;
font-size:.9em}table{border-collapse:collapse;width:100%;font-size:.93em}td,th{padding:5px 8px;
border-bottom:1px solid #e3e8ee;text-align:left;vertical-align:top}th{background:#f4f7fa}
td.n{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}.plot{width:100%;height:auto}
.pt{font-weight:600;font-size:13px}.tick{font-size:11px;fill:#5b6b7c}.axis{font-size:12px;fill:#1d2733}
.grid{stroke:#e3e8ee}.frame{fill:none;stroke:#9aa7b4}.note{color:#5b6b7c;font-size:.9em}
.ok{color:#217a3c}.warn{color:#a35c00}.key span{display:inline-block;width:12px;height:12px;
margin:0 4px 0 12px;vertical-align:-1px;opacity:.5}
)css";

std::string f(const char* format, double v) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string date_of(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

std::string smoothness_words(double sparc) {
  if (!std::isfinite(sparc)) return "not computable";
  if (sparc > -1.6) return "smooth";
  if (sparc > -2.5) return "somewhat jerky";
  return "jerky, broken into many small movements";
}

std::string card(const std::string& value, const std::string& label) {
  return "<div class=\"card\"><div class=\"v\">" + value + "</div><div class=\"l\">" + label +
         "</div></div>\n";
}

std::string row(const std::string& name, const std::string& value, const std::string& meaning) {
  return "<tr><td>" + name + "</td><td class=\"n\">" + value + "</td><td>" + meaning + "</td></tr>\n";
}

std::string metrics_table(const MovementMetrics& m) {
  std::string t = "<table><tr><th>Measure</th><th>Value</th><th>What it means</th></tr>\n";
  t += row("Elbow flexion range of motion",
           f("%.0f&deg;", m.elbow_flexion_rom_deg) + " (" + f("%.0f", m.elbow_flexion_min_deg) + "&ndash;" +
               f("%.0f&deg;", m.elbow_flexion_max_deg) + ")",
           "How far the elbow bent and straightened. 0&deg; is a straight arm.");
  t += row("Shoulder elevation range",
           f("%.0f&deg;", m.shoulder_elevation_range_deg) + " (" + f("%.0f", m.shoulder_elevation_min_deg) +
               "&ndash;" + f("%.0f&deg;", m.shoulder_elevation_max_deg) + ")",
           "How high the upper arm was lifted away from the body. 0&deg; is hanging down.");
  t += row("Wrist path length", f("%.2f m", m.wrist_path_length_m), "Total distance the wrist travelled.");
  t += row("Movement time", f("%.1f s", m.movement_time_s),
           "From the start of the movement to its end (speed above 5 % of its peak).");
  t += row("Mean speed", f("%.2f m/s", m.mean_speed_mps), "Average wrist speed while moving.");
  t += row("Peak speed", f("%.2f m/s", m.peak_speed_mps), "Fastest wrist speed.");
  t += row("Velocity peaks", std::to_string(m.velocity_peaks),
           "How many times the wrist sped up and slowed down. A single smooth reach has one; "
           "corrections and hesitations add more.");
  t += row("Smoothness (SPARC)", f("%.2f", m.sparc),
           "Spectral arc length of the speed profile. Closer to 0 is smoother; a perfectly smooth "
           "single reach scores about &minus;1.4. This session: " +
               smoothness_words(m.sparc) + ".");
  t += row("Smoothness (LDLJ)", f("%.1f", m.ldlj),
           "Log dimensionless jerk: how abruptly the movement changes. A perfectly smooth single "
           "reach scores &minus;5.3; more negative means less smooth. Compare sessions of the same "
           "exercise.");
  return t + "</table>\n";
}

std::vector<detail::Band> quality_bands(const DataQuality& q) {
  std::vector<detail::Band> b;
  for (const auto& i : q.occlusions) b.push_back({i.t_start_s, i.t_end_s, "#f0a500"});
  for (const auto& i : q.degraded) b.push_back({i.t_start_s, i.t_end_s, "#d64545"});
  return b;
}

std::string plots(const SessionData& d, const DataQuality& q) {
  detail::Series flex{"elbow flexion", "#1f6fb2", {}, {}}, elev{"shoulder elevation", "#2e9e5b", {}, {}};
  detail::Series fw{"forward", "#1f6fb2", {}, {}}, up{"up", "#2e9e5b", {}, {}},
      side{"sideways", "#8a4fbf", {}, {}};
  detail::Series front{"wrist seen from the front", "#1f6fb2", {}, {}};
  const Eigen::Vector3d fwd = d.session.meta.subject.forward_W.normalized();
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
  const double t0 = d.states.empty() ? 0.0 : static_cast<double>(d.states.front().t_meas_ns - d.t0_ns) * 1e-9;
  for (const auto& s : d.states) {
    const double t = static_cast<double>(s.t_meas_ns - d.t0_ns) * 1e-9 - t0;
    const Eigen::Vector3d p = Eigen::Vector3d(s.p_wrist_W[0], s.p_wrist_W[1], s.p_wrist_W[2]) -
                              Eigen::Vector3d(s.p_shoulder_W[0], s.p_shoulder_W[1], s.p_shoulder_W[2]);
    flex.x.push_back(t), flex.y.push_back(s.elbow_flexion_deg);
    elev.x.push_back(t), elev.y.push_back(s.shoulder_elevation_deg);
    fw.x.push_back(t), fw.y.push_back(100.0 * p.dot(fwd));
    up.x.push_back(t), up.y.push_back(100.0 * p.z());
    side.x.push_back(t), side.y.push_back(100.0 * p.dot(right));
    front.x.push_back(100.0 * p.dot(right)), front.y.push_back(100.0 * p.z());
  }
  const auto bands = quality_bands(q);
  std::string h =
      "<p class=\"key note\">Shaded:<span style=\"background:#f0a500\"></span>camera lost "
      "the wrist band<span style=\"background:#d64545\"></span>tracking from the motion "
      "sensor alone (less accurate)</p>\n";
  h += detail::line_plot({flex, elev}, bands, {"Joint angles", "time (s)", "degrees"});
  h +=
      detail::line_plot({fw, up, side}, bands, {"Wrist position relative to the shoulder", "time (s)", "cm"});
  h += detail::line_plot({front}, {},
                         {"Wrist path seen from the front (patient's right to the right)", "sideways (cm)",
                          "up (cm)", 880, 360, true});
  return h;
}

std::string quality_section(const DataQuality& q) {
  const bool good = q.fraction_inertial < 0.05 && q.imu_gaps == 0;
  std::string h = "<p class=\"" + std::string(good ? "ok" : "warn") + "\">" +
                  (good ? "Good data: the camera saw the wrist band for most of the session."
                        : "Part of this session was tracked with reduced accuracy; see the shaded "
                          "periods in the plots.") +
                  "</p>\n<table><tr><th>Item</th><th>Value</th><th>What it means</th></tr>\n";
  h += row("Recorded duration", f("%.1f s", q.duration_s), "");
  h += row("Camera frames with the band found",
           std::to_string(q.detections_ok) + " of " + std::to_string(q.detections),
           "The camera corrects the motion sensor's drift each time it sees the band.");
  h += row("Occlusions", std::to_string(q.occlusions.size()),
           "Periods where the band was hidden (e.g. behind the body); short ones are bridged.");
  h += row(
      "Sensor-only periods",
      std::to_string(q.degraded.size()) + " (" + f("%.1f %% of the time", 100.0 * q.fraction_inertial) + ")",
      "Camera missing for longer: positions come from the motion sensor alone and are less "
      "accurate.");
  h += row("Motion sensor gaps",
           std::to_string(q.imu_gaps) + " in " + std::to_string(q.imu_samples) + " samples",
           "Lost sensor samples (radio or cable problems).");
  return h + "</table>\n";
}

}  // namespace

std::string report_html(const SessionData& d, const SessionMetrics& m, const DataQuality& q) {
  const auto& s = d.session.meta;
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>armtrack "
      "report " +
      html_escape(s.patient_id) + " " + html_escape(s.session_id) + "</title>\n<style>" + kStyle +
      "</style></head><body>\n";
  h += "<h1>Arm movement report</h1>\n<p class=\"sub\">Patient <b>" + html_escape(s.patient_id) +
       "</b> &middot; session " + html_escape(s.session_id) + " &middot; " + date_of(s.t_start_ns) +
       " &middot; exercise: " + (s.pattern.empty() ? "not stated" : html_escape(s.pattern)) + " &middot; " +
       f("%.0f s", q.duration_s) + " &middot; recording " +
       (d.session.status == SessionStatus::kComplete      ? "complete"
        : d.session.status == SessionStatus::kInterrupted ? "<span class=\"warn\">interrupted</span>"
        : d.session.status == SessionStatus::kIncomplete
            ? "<span class=\"warn\">incomplete (samples were lost while recording)</span>"
            : "still open") +
       "</p>\n";
  if (d.states.empty()) h += "<p class=\"warn\">This session has no arm positions to analyse.</p>\n";
  h += "<h2>At a glance</h2>\n<div class=\"cards\">\n";
  h += card(f("%.0f&deg;", m.session.elbow_flexion_rom_deg), "elbow range of motion");
  h += card(f("%.0f&deg;", m.session.shoulder_elevation_range_deg), "shoulder elevation range");
  h += card(m.cyclic ? std::to_string(m.repetitions.size()) + f(" <small>every %.1f s</small>", m.period_s)
                     : "&ndash;",
            m.cyclic ? "repetitions found" : "no repeating movement found");
  h += card(f("%.2f", m.session.sparc), "smoothness (SPARC): " + smoothness_words(m.session.sparc));
  h += card(f("%.2f m", m.session.wrist_path_length_m), "distance travelled by the wrist");
  h += card(f("%.2f m/s", m.session.peak_speed_mps), "peak wrist speed");
  h += "</div>\n<h2>Whole session</h2>\n" + metrics_table(m.session);
  h += "<h2>Over time</h2>\n" + plots(d, q);
  if (!m.repetitions.empty()) {
    h += "<h2>Repetitions</h2>\n<p class=\"note\">Found automatically from the repeating wrist "
         "movement. Similar values from one repetition to the next mean a steady performance.</p>\n"
         "<table><tr><th>#</th><th>start (s)</th><th>elbow ROM</th><th>shoulder range</th>"
         "<th>path</th><th>peak speed</th><th>peaks</th><th>SPARC</th><th>LDLJ</th></tr>\n";
    for (std::size_t i = 0; i < m.repetitions.size(); ++i) {
      const auto& r = m.repetitions[i];
      h += "<tr><td>" + std::to_string(i + 1) + "</td><td class=\"n\">" + f("%.1f", r.t_start_s) +
           "</td><td class=\"n\">" + f("%.0f&deg;", r.elbow_flexion_rom_deg) + "</td><td class=\"n\">" +
           f("%.0f&deg;", r.shoulder_elevation_range_deg) + "</td><td class=\"n\">" +
           f("%.2f m", r.wrist_path_length_m) + "</td><td class=\"n\">" + f("%.2f m/s", r.peak_speed_mps) +
           "</td><td class=\"n\">" + std::to_string(r.velocity_peaks) + "</td><td class=\"n\">" +
           f("%.2f", r.sparc) + "</td><td class=\"n\">" + f("%.1f", r.ldlj) + "</td></tr>\n";
    }
    h += "</table>\n";
  }
  h += "<h2>Data quality</h2>\n" + quality_section(q);
  h += "<p class=\"note\">armtrack " + std::string(kVersion) + " &middot; positions from track '" +
       html_escape(d.track) + "' &middot; session key " + std::to_string(d.session.key) +
       " &middot; the same figures are available as JSON (armtrack sessions report --json).</p>\n";
  return h + "</body></html>\n";
}

}  // namespace armtrack::store
