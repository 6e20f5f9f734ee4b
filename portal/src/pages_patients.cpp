// The patients list and one patient's progress page, with its notes and alert settings.
#include <armtrack/portal/alerts.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

#include "html.hpp"

namespace armtrack::portal::detail {

namespace {

constexpr std::int64_t kDayNs = 86400LL * 1'000'000'000LL;

struct Overview {
  Patient patient;
  std::optional<SessionSummary> newest;
  std::int64_t this_week = 0;
  std::vector<Alert> alerts;
};

Overview overview(App& app, const std::string& code, std::int64_t now) {
  Overview o;
  o.patient = app.index().patient(code).value_or(Patient{code, {}, 0});
  const auto recent = app.index().sessions(code, now - 15 * kDayNs);
  const auto newest = app.index().sessions(code, std::numeric_limits<std::int64_t>::min(), 1);
  if (!newest.empty()) o.newest = newest.front();
  o.this_week = app.index().count_sessions(code, week_start_ns(now));
  o.alerts = evaluate_alerts(o.patient.thresholds, recent, o.newest ? &*o.newest : nullptr, o.this_week, now);
  return o;
}

std::string alert_list(const std::vector<Alert>& alerts) {
  if (alerts.empty()) return "<span class=\"ok\">none</span>";
  std::string h = "<ul class=\"alerts\">";
  for (const auto& a : alerts) h += "<li class=\"alert alert-" + esc(a.kind) + "\">" + esc(a.text) + "</li>";
  return h + "</ul>";
}

std::string week_text(const Overview& o) {
  const int p = o.patient.thresholds.sessions_per_week;
  return std::to_string(o.this_week) + (p > 0 ? " of " + std::to_string(p) : " (none prescribed)");
}

std::string patient_url(const std::string& code) { return "/patients/" + url_part(code); }

}  // namespace

Response patients_page(Ctx& c) {
  const auto now = c.app.now_ns();
  const auto codes = c.app.index().assigned(c.who->account.id);
  std::string rows;
  int with_alerts = 0;
  for (const auto& code : codes) {
    const auto o = overview(c.app, code, now);
    with_alerts += o.alerts.empty() ? 0 : 1;
    const bool live = c.app.live() && c.app.live()->status(code, now).online;
    rows += "<tr><th scope=\"row\"><a href=\"" + patient_url(code) + "\">" + esc(code) + "</a></th><td>" +
            (o.newest ? "<a href=\"" + patient_url(code) + "/sessions/" + url_part(o.newest->session_id) +
                            "\">" + when(o.newest->t_start_ns) + "</a>"
                      : "no session yet") +
            "</td><td class=\"n\">" + week_text(o) + "</td><td>" + alert_list(o.alerts) + "</td><td>" +
            (live ? "<a class=\"live-badge\" href=\"" + patient_url(code) + "/live\">live now</a>" : "") +
            "</td></tr>\n";
  }
  std::string b = "<h1>Your patients</h1>\n";
  if (codes.empty()) {
    b += "<p>No patients are assigned to you yet. An administrator assigns them (<code>armtrack portal user "
         "assign NAME PATIENT</code>, or the Accounts page).</p>\n";
  } else {
    b += "<p class=\"sub\">" + std::to_string(codes.size()) + " patient(s), " + std::to_string(with_alerts) +
         " with alerts. Weeks start on Monday.</p>\n<table class=\"grid\" id=\"patients\"><caption "
         "class=\"sr\">"
         "Assigned patients</caption><thead><tr><th scope=\"col\">Patient</th><th scope=\"col\">Last "
         "session</th>"
         "<th scope=\"col\">Sessions this week</th><th scope=\"col\">Alerts</th><th "
         "scope=\"col\">Live</th></tr>"
         "</thead><tbody>\n" +
         rows + "</tbody></table>\n";
  }
  c.audit("view", "ok");
  return html_response(200, layout(c, {"Patients", "patients", b, {}}));
}

namespace {

std::string progress_json(const std::vector<SessionSummary>& sessions) {
  nlohmann::json points = nlohmann::json::array();
  auto v = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  for (auto it = sessions.rbegin(); it != sessions.rend(); ++it) {
    if (!it->has_metrics) continue;
    points.push_back({{"t", static_cast<double>(it->t_start_ns) * 1e-9},
                      {"id", it->session_id},
                      {"rom", v(it->elbow_rom_deg)},
                      {"peak", v(it->elbow_max_deg)},
                      {"shoulder", v(it->shoulder_range_deg)},
                      {"sparc", v(it->sparc)},
                      {"ldlj", v(it->ldlj)},
                      {"occluded", v(100.0 * it->fraction_occluded)},
                      {"inertial", v(100.0 * it->fraction_inertial)}});
  }
  return points.dump();
}

std::string sessions_table(const std::string& code, const std::vector<SessionSummary>& sessions) {
  std::string h =
      "<table class=\"grid\" id=\"sessions\"><caption class=\"sr\">Sessions, newest "
      "first</caption><thead><tr>"
      "<th scope=\"col\">Date</th><th scope=\"col\">Exercise</th><th scope=\"col\">Duration</th>"
      "<th scope=\"col\">Elbow ROM</th><th scope=\"col\">Peak flexion</th><th scope=\"col\">Shoulder "
      "range</th>"
      "<th scope=\"col\">SPARC</th><th scope=\"col\">LDLJ</th><th scope=\"col\">Occluded</th>"
      "<th scope=\"col\">Sensor only</th></tr></thead><tbody>\n";
  for (const auto& s : sessions) {
    const bool m = s.has_metrics;
    auto cell = [&](const char* f, double x) { return "<td class=\"n\">" + (m ? num(f, x) : "") + "</td>"; };
    h += "<tr><th scope=\"row\"><a href=\"" + patient_url(code) + "/sessions/" + url_part(s.session_id) +
         "\">" + when(s.t_start_ns) + "</a>" +
         (s.status == "open" ? " <span class=\"tag\">recording</span>" : "") +
         (s.status == "interrupted" ? " <span class=\"tag warn\">interrupted</span>" : "") +
         (s.status == "incomplete" ? " <span class=\"tag warn\">incomplete</span>" : "") + "</th><td>" +
         esc(s.pattern.empty() ? "\xE2\x80\x93" : s.pattern) + "</td><td class=\"n\">" +
         duration_text(s.duration_s) + "</td>" + cell("%.0f\xC2\xB0", s.elbow_rom_deg) +
         cell("%.0f\xC2\xB0", s.elbow_max_deg) + cell("%.0f\xC2\xB0", s.shoulder_range_deg) +
         cell("%.2f", s.sparc) + cell("%.1f", s.ldlj) + cell("%.0f %%", 100.0 * s.fraction_occluded) +
         cell("%.0f %%", 100.0 * s.fraction_inertial) + "</tr>\n";
  }
  return h + "</tbody></table>\n";
}

std::string settings_form(const Ctx& c, const Patient& p) {
  const auto& t = p.thresholds;
  auto field = [](const char* id, const char* label, const std::string& value, const char* attrs) {
    return std::string("<div><label for=\"") + id + "\">" + label + "</label><input id=\"" + id +
           "\" name=\"" + id + "\" type=\"number\" value=\"" + value + "\" " + attrs + "></div>";
  };
  return "<form method=\"post\" action=\"" + patient_url(p.code) + "/settings\" class=\"settings\">" +
         csrf_field(c) +
         field("sessions_per_week", "Prescribed sessions a week", std::to_string(t.sessions_per_week),
               "min=\"0\" max=\"50\" step=\"1\"") +
         field("flexion_drop_deg", "Alert: peak flexion below the two-week median by (\xC2\xB0)",
               num("%.0f", t.flexion_drop_deg), "min=\"1\" max=\"90\" step=\"1\"") +
         field("poor_data_percent", "Alert: session occluded or sensor-only above (%)",
               num("%.0f", 100.0 * t.poor_data_fraction), "min=\"1\" max=\"100\" step=\"1\"") +
         field("no_data_hours", "Alert: no data for (hours)", num("%.0f", t.no_data_hours),
               "min=\"1\" max=\"2000\" step=\"1\"") +
         "<button type=\"submit\">Save</button></form>\n";
}

std::string notes_section(const Ctx& c, const std::string& code) {
  std::string h = "<form method=\"post\" action=\"" + patient_url(code) + "/notes\" class=\"stack\">" +
                  csrf_field(c) +
                  "<label for=\"note\">Add a note</label><textarea id=\"note\" name=\"text\" rows=\"3\" "
                  "maxlength=\"4000\" required></textarea><button type=\"submit\">Add note</button></form>\n";
  const auto notes = c.app.index().notes(code);
  if (notes.empty()) return h + "<p class=\"note\">No notes yet.</p>\n";
  h += "<ol class=\"notes\" id=\"notes\">";
  for (const auto& n : notes)
    h += "<li><div class=\"meta\">" + when(n.t_ns) + " &middot; " + esc(n.author) + "</div><p>" +
         esc(n.text) + "</p></li>";
  return h + "</ol>\n";
}

}  // namespace

Response patient_page(Ctx& c) {
  const auto& code = c.target.patient;
  const auto now = c.app.now_ns();
  const auto o = overview(c.app, code, now);
  const auto sessions = c.app.index().sessions(code);
  const bool live = c.app.live() && c.app.live()->status(code, now).online;
  std::string b =
      "<h1>Patient " + esc(code) +
      (live ? " <a class=\"live-badge\" href=\"" + patient_url(code) + "/live\">live now</a>" : "") +
      "</h1>\n";
  b += "<div class=\"cards\"><div class=\"card\"><div class=\"v\" id=\"session-count\">" +
       std::to_string(sessions.size()) +
       "</div><div class=\"l\">sessions recorded</div></div>"
       "<div class=\"card\"><div class=\"v\">" +
       (o.newest ? day(o.newest->t_start_ns) : "\xE2\x80\x93") +
       "</div><div class=\"l\">last session</div></div><div class=\"card\"><div class=\"v\">" + week_text(o) +
       "</div><div class=\"l\">sessions this week</div></div></div>\n<h2>Alerts</h2>\n" +
       alert_list(o.alerts);
  b += "\n<h2>Progress over the weeks</h2>\n<p class=\"note\">One point per session. The figures come from "
       "the "
       "smoothed re-fusion of each session where one could be made.</p>\n"
       "<div class=\"charts\"><figure><figcaption id=\"cap-rom\">Range of motion (degrees)</figcaption>"
       "<div class=\"chart\" id=\"chart-rom\" role=\"img\" aria-labelledby=\"cap-rom\"></div></figure>"
       "<figure><figcaption id=\"cap-smooth\">Smoothness: SPARC and LDLJ (closer to 0 is "
       "smoother)</figcaption>"
       "<div class=\"chart\" id=\"chart-smooth\" role=\"img\" aria-labelledby=\"cap-smooth\"></div></figure>"
       "<figure><figcaption id=\"cap-quality\">Data quality: share of the session occluded or tracked by the "
       "motion sensor alone (%)</figcaption><div class=\"chart\" id=\"chart-quality\" role=\"img\" "
       "aria-labelledby=\"cap-quality\"></div></figure></div>\n" +
       data_block("progress-data", progress_json(sessions));
  b += "<h2>Sessions</h2>\n" + (sessions.empty() ? std::string("<p>No sessions recorded yet.</p>\n")
                                                 : sessions_table(code, sessions));
  b += "<div class=\"two\"><section><h2>Notes</h2>\n" + notes_section(c, code) +
       "</section><section><h2>Prescription "
       "and alerts</h2>\n" +
       settings_form(c, o.patient) + "</section></div>\n";
  c.audit("view", "ok");
  return html_response(200, layout(c, {"Patient " + code, "patients", b, {"patient.js"}}));
}

Response note_submit(Ctx& c) {
  const auto* text = c.form.get("text");
  if (!text || text->empty() || text->size() > 4000)
    return text_response(400, "A note needs 1 to 4000 characters.");
  c.app.index().add_note({0, c.target.patient, c.user(), c.app.now_ns(), *text});
  c.audit("note", "ok");
  return redirect(patient_url(c.target.patient) + "#notes");
}

Response settings_submit(Ctx& c) {
  auto number = [&](const char* k, double lo, double hi) -> std::optional<double> {
    const auto* v = c.form.get(k);
    if (!v) return std::nullopt;
    try {
      std::size_t used = 0;
      const double d = std::stod(*v, &used);
      if (used != v->size() || !(d >= lo && d <= hi)) return std::nullopt;
      return d;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  const auto spw = number("sessions_per_week", 0, 50), drop = number("flexion_drop_deg", 1, 90),
             poor = number("poor_data_percent", 1, 100), hours = number("no_data_hours", 1, 2000);
  if (!spw || !drop || !poor || !hours)
    return text_response(400,
                         "Expected: sessions a week 0-50, flexion drop 1-90 degrees, data share 1-100 %, "
                         "no data 1-2000 hours.");
  c.app.index().set_thresholds(c.target.patient, {static_cast<int>(*spw), *drop, *poor / 100.0, *hours});
  c.audit("settings", "ok");
  return redirect(patient_url(c.target.patient));
}

}  // namespace armtrack::portal::detail
