// The live pages: the sessions running now, one patient's live arm, and its event stream.
#include <nlohmann/json.hpp>

#include "html.hpp"
#include "live_stream.hpp"

namespace armtrack::portal::detail {

namespace {

std::string yes_no(bool v, const char* yes, const char* no) {
  return std::string("<span class=\"") + (v ? "ok" : "warn") + "\">" + (v ? yes : no) + "</span>";
}

std::string link_text(const LiveStatus& s) {
  for (const auto& n : s.nodes)
    if (n.node == "link") {
      const bool fine = n.alive && (n.status.empty() || n.status.rfind("connected", 0) == 0);
      return std::string("<span class=\"") + (fine ? "ok" : "warn") + "\">" +
             esc(n.status.empty() ? (n.alive ? "connected" : "no news") : n.status) + "</span>";
    }
  return "<span class=\"note\">none (home's own bus)</span>";
}

const std::string kNoBus =
    "<p class=\"warn\">This portal was started without the DDS bus (--no-live): live sessions cannot be "
    "shown.</p>\n";

}  // namespace

Response live_list_page(Ctx& c) {
  std::string b = "<h1>Live now</h1>\n";
  if (!c.app.live()) return html_response(200, layout(c, {"Live now", "live", b + kNoBus, {}}));
  const auto now = c.app.now_ns();
  std::string rows;
  int n = 0;
  for (const auto& code : c.app.live()->live_patients(now)) {
    if (!c.app.index().is_assigned(c.who->account.id, code)) continue;
    const auto s = c.app.live()->status(code, now);
    const auto& t = s.shown == LiveTrack::kLagged ? s.lagged : s.causal;
    ++n;
    rows += "<tr><th scope=\"row\"><a href=\"/patients/" + url_part(code) + "/live\">" + esc(code) +
            "</a></th><td>" + esc(s.session) + (s.playback ? " (playback)" : "") + "</td><td>" +
            (s.online ? yes_no(true, "online", "") : yes_no(false, "", "patient offline")) + "</td><td>" +
            (s.shown == LiveTrack::kLagged ? "smoothed, slightly behind" : "as measured") +
            "</td><td class=\"n\">" + num("%.0f", t.rate_hz) + " of " + num("%.0f", t.expected_rate_hz) +
            "</td><td class=\"n\">" + std::to_string(t.deadline_missed) + "</td><td>" +
            yes_no(t.alive, "sending", "stopped") + "</td><td>" +
            esc(s.last ? mode_text(s.last->flags) : "") + "</td><td>" + link_text(s) + "</td></tr>\n";
  }
  if (n == 0) {
    b += "<p>None of your patients is in a session right now.</p>\n";
  } else {
    b += "<table class=\"grid\" id=\"live\"><caption class=\"sr\">Sessions running now</caption><thead><tr>"
         "<th scope=\"col\">Patient</th><th scope=\"col\">Session</th><th scope=\"col\">State</th>"
         "<th scope=\"col\">Arm shown</th><th scope=\"col\">Updates a second</th><th scope=\"col\">Late "
         "updates</th>"
         "<th scope=\"col\">Home system</th><th scope=\"col\">Tracking</th><th scope=\"col\">Home "
         "link</th></tr></thead>"
         "<tbody>\n" +
         rows + "</tbody></table>\n";
  }
  b += "<p class=\"note\">As of " + when(now) +
       ". <a href=\"/live\">Refresh</a>. Late updates: how often the arm position came more "
       "than 50 ms after the one before (DDS deadline misses).</p>\n";
  c.audit("view live list", "ok");
  return html_response(200, layout(c, {"Live now", "live", b, {}}));
}

Response live_page(Ctx& c) {
  const auto& code = c.target.patient;
  std::string b = "<p class=\"crumbs\"><a href=\"/patients/" + url_part(code) + "\">Patient " + esc(code) +
                  "</a></p>\n<h1>Live: patient " + esc(code) + "</h1>\n";
  if (!c.app.live()) return html_response(200, layout(c, {"Live " + code, "live", b + kNoBus, {}}));
  const auto s = c.app.live()->status(code, c.app.now_ns());
  const nlohmann::json data = {{"events", "/patients/" + url_part(code) + "/live/events"},
                               {"patient", code},
                               {"forward", s.forward_W}};
  b +=
      "<p id=\"live-state\" class=\"banner\" role=\"status\" "
      "aria-live=\"polite\">Connecting\xE2\x80\xA6</p>\n"
      "<div class=\"viewer\"><canvas id=\"arm-view\" role=\"img\" aria-label=\"3D view of the patient's arm, "
      "live\">"
      "</canvas>\n<dl class=\"readout\"><dt>Elbow flexion</dt><dd id=\"r-flexion\">\xE2\x80\x93</dd>"
      "<dt>Shoulder elevation</dt><dd id=\"r-elevation\">\xE2\x80\x93</dd><dt>Plane of elevation</dt>"
      "<dd id=\"r-plane\">\xE2\x80\x93</dd><dt>Shoulder rotation</dt><dd id=\"r-rotation\">\xE2\x80\x93</dd>"
      "<dt>Tracking</dt><dd id=\"r-mode\">\xE2\x80\x93</dd><dt>Arm shown</dt><dd "
      "id=\"r-track\">\xE2\x80\x93</dd>"
      "<dt>Last update</dt><dd id=\"r-age\">\xE2\x80\x93</dd>"
      "<dt>Delay to screen</dt><dd id=\"r-delay\">\xE2\x80\x93</dd></dl></div>\n"
      "<h2>Connection details</h2>\n<table class=\"grid\" id=\"qos\"><caption class=\"sr\">What arrives from "
      "the patient's home</caption><thead><tr><th scope=\"col\">Data</th><th scope=\"col\">Updates a "
      "second</th>"
      "<th scope=\"col\">Late updates</th><th scope=\"col\">Sender</th><th "
      "scope=\"col\">Status</th></tr>"
      "</thead><tbody id=\"qos-rows\"><tr><td colspan=\"5\">waiting for the first "
      "report</td></tr></tbody></table>\n"
      "<p>Home link: <span id=\"link-state\">\xE2\x80\x93</span></p>\n" +
      data_block("live-data", data.dump());
  c.audit("view", "ok");
  return html_response(200, layout(c, {"Live " + code, "live", b, {"live.js"}}));
}

Response live_events(Ctx& c) {
  if (!c.app.live()) return text_response(503, "This portal runs without the DDS bus.");
  // The browser's own reconnection sends Last-Event-ID; the page, when it reopens a stream that went
  // silent without an error, cannot set that header and gives the same cursor as ?last=.
  const auto* last = c.req.header("last-event-id");
  if (!last) last = c.query.get("last");
  auto stream =
      std::make_shared<LiveStream>(c.app, c.target.patient, c.who->account.id, c.who->session.token_hash,
                                   last ? parse_event_id(*last) : StreamCursor{});
  c.app.audit_once(c.who->session.token_hash + c.target.patient, c.user(), c.target.patient, "", "live watch",
                   c.address());
  Response r;
  r.stream = std::move(stream);
  r.set("Content-Type", "text/event-stream");
  r.set("Cache-Control", "no-store");
  return r;
}

}  // namespace armtrack::portal::detail
