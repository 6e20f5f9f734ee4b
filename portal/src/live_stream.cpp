#include "live_stream.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace armtrack::portal::detail {

namespace {
std::int64_t ns(std::chrono::seconds s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(s).count();
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

nlohmann::json track_json(const TrackState& t, std::int64_t now_ns) {
  return {{"present", t.present},
          {"rate_hz", t.rate_hz},
          {"expected_hz", t.expected_rate_hz},
          {"samples", t.samples},
          {"deadline_missed", t.deadline_missed},
          {"alive", t.alive},
          {"age_s", t.last_recv_ns ? static_cast<double>(now_ns - t.last_recv_ns) * 1e-9 : -1.0}};
}
}  // namespace

std::string event_id(const LiveSample& s) {
  return s.session + (s.track == LiveTrack::kLagged ? "/l/" : "/c/") + std::to_string(s.seq);
}

std::string sample_json(const LiveSample& s) {
  auto v3 = [](const std::array<double, 3>& p) {
    std::string o = "[";  // appended piece by piece: GCC 12 misreads a + chain here (-Wrestrict)
    o += fixed(p[0], 4);
    o += ',';
    o += fixed(p[1], 4);
    o += ',';
    o += fixed(p[2], 4);
    o += ']';
    return o;
  };
  return "{\"seq\":" + std::to_string(s.seq) + ",\"t\":" + fixed(static_cast<double>(s.t_meas_ns) * 1e-6, 3) +
         ",\"track\":\"" + to_string(s.track) + "\",\"s\":" + v3(s.shoulder) + ",\"e\":" + v3(s.elbow) +
         ",\"w\":" + v3(s.wrist) + ",\"flexion\":" + fixed(s.flexion_deg, 2) +
         ",\"elevation\":" + fixed(s.elevation_deg, 2) + ",\"plane\":" + fixed(s.plane_deg, 2) +
         ",\"rotation\":" + fixed(s.rotation_deg, 2) + ",\"flags\":" + std::to_string(s.flags) +
         ",\"lag\":" + fixed(s.lag_s, 3) + "}";
}

const char* mode_text(std::uint32_t flags) {
  if (flags & kFlagAmbiguous) return "uncertain: two arm poses fit what the camera sees";
  if (flags & kFlagInertialOnly) return "motion sensor only: the camera has lost the band";
  if (flags & kFlagOccluded) return "band hidden for a moment: bridged by the motion sensor";
  return "camera and motion sensor";
}

std::string status_json(const LiveStatus& s, std::int64_t now_ns) {
  nlohmann::json nodes = nlohmann::json::array();
  nlohmann::json link = nullptr;
  for (const auto& n : s.nodes) {
    nlohmann::json j = {{"node", n.node},
                        {"topic", n.topic},
                        {"reader", n.reader},
                        {"rate_hz", n.rate_hz},
                        {"expected_hz", n.expected_rate_hz},
                        {"deadline_missed", n.deadline_missed},
                        {"samples_lost", n.samples_lost},
                        {"alive", n.alive},
                        {"alarms", n.alarms},
                        {"status", n.status},
                        {"age_s", static_cast<double>(now_ns - n.t_recv_ns) * 1e-9}};
    if (n.node == "link") link = j;
    nodes.push_back(std::move(j));
  }
  nlohmann::json j = {
      {"online", s.online},
      {"session", s.session},
      {"session_open", s.session_open},
      {"pattern", s.pattern},
      {"playback", s.playback},
      {"shown", to_string(s.shown)},
      {"causal", track_json(s.causal, now_ns)},
      {"lagged", track_json(s.lagged, now_ns)},
      {"nodes", nodes},
      {"link", link},
      {"forward", s.forward_W},
      {"offline_since_ms", s.offline_since_ns ? static_cast<double>(s.offline_since_ns) * 1e-6 : 0.0},
      {"mode", s.last ? mode_text(s.last->flags) : ""}};
  return j.dump();
}

LiveStream::LiveStream(App& app, std::string patient, std::int64_t account_id, std::string token_hash,
                       StreamCursor resume)
    : app_(app),
      hub_(*app.live()),
      patient_(std::move(patient)),
      account_id_(account_id),
      token_hash_(std::move(token_hash)),
      cursor_(std::move(resume)) {
  started_ns_ = last_check_ns_ = app_.now_ns();
}

void LiveStream::start(std::function<void()> wake) {
  std::lock_guard lock(m_);
  watch_ = hub_.watch(patient_, std::move(wake));
}

void LiveStream::stop() {
  std::lock_guard lock(m_);
  if (watch_) hub_.unwatch(watch_);
  watch_ = 0;
  finished_ = true;
}

bool LiveStream::finished() const {
  std::lock_guard lock(m_);
  return finished_;
}

std::string LiveStream::poll() {
  std::lock_guard lock(m_);
  if (finished_) return "";
  const auto now = app_.now_ns();
  std::string out;
  if (last_status_ns_ == 0) out += "retry: 500\n\n";
  if (now - last_check_ns_ >= ns(app_.options().live_recheck)) {
    last_check_ns_ = now;
    if (!app_.still_valid(token_hash_) || !app_.index().is_assigned(account_id_, patient_)) {
      finished_ = true;
      return out +
             "event: end\ndata: {\"why\":\"your sign-in ended or the patient is no longer assigned to "
             "you\"}\n\n";
    }
  }
  if (now - started_ns_ >= ns(app_.options().live_max_duration)) {
    finished_ = true;  // the browser reconnects and resumes from its Last-Event-ID
    return out;
  }
  const auto shown = hub_.preferred(patient_, now);
  const auto newest = hub_.newest(patient_, shown);
  if (newest && (!cursor_.valid || cursor_.track != shown || cursor_.session != newest->session)) {
    // A new viewer, another track or another session: start at the newest state.
    cursor_ = {newest->session, shown, newest->seq > 0 ? newest->seq - 1 : 0, true};
    out += "event: reset\ndata: {\"track\":\"" + std::string(to_string(shown)) + "\"}\n\n";
  }
  if (cursor_.valid) {
    std::uint64_t missed = 0;
    const auto samples =
        hub_.read(patient_, cursor_.track, cursor_.session, cursor_.after_seq, 1000, &missed);
    if (missed > 0) out += "event: gap\ndata: {\"missed\":" + std::to_string(missed) + "}\n\n";
    for (const auto& s : samples) {
      out += "id: " + event_id(s) + "\ndata: " + sample_json(s) + "\n\n";
      cursor_.after_seq = s.seq;
    }
  }
  if (now - last_status_ns_ >= 1'000'000'000) {
    last_status_ns_ = now;
    out += "event: status\ndata: " + status_json(hub_.status(patient_, now), now) + "\n\n";
  }
  return out;
}

}  // namespace armtrack::portal::detail
