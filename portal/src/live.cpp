#include <armtrack/portal/live.hpp>

#include <algorithm>

namespace armtrack::portal {

const char* to_string(LiveTrack track) { return track == LiveTrack::kLagged ? "lagged" : "causal"; }

void LiveHub::on_sample(const LiveSample& s) {
  std::vector<std::function<void()>> wake;
  {
    std::lock_guard lock(m_);
    auto& p = patients_[s.patient];
    p.info.patient = s.patient;
    if (p.info.session.empty() || (!p.info.session_open && p.info.session != s.session))
      p.info.session = s.session;
    auto& t = track_of(p, s.track);
    t.ring.push_back(s);
    while (t.ring.size() > options_.ring) t.ring.pop_front();
    t.state.present = true;
    t.state.alive = true;
    ++t.state.samples;
    t.state.last_recv_ns = s.t_recv_ns;
    t.state.last_seq = s.seq;
    t.recent_recv.push_back(s.t_recv_ns);
    while (!t.recent_recv.empty() && t.recent_recv.front() < s.t_recv_ns - 1'000'000'000)
      t.recent_recv.pop_front();
    for (const auto& [id, w] : watchers_)
      if (w.patient == s.patient) wake.push_back(w.wake);
  }
  for (const auto& f : wake) f();
}

void LiveHub::on_session(const std::string& patient, const std::string& session, bool open,
                         const std::string& pattern, bool playback, const std::array<double, 3>& forward_W) {
  std::lock_guard lock(m_);
  auto& p = patients_[patient];
  p.info.patient = patient;
  if (!open && p.info.session != session && p.info.session_open) return;  // an older session closing
  p.info.session = session;
  p.info.session_open = open;
  p.info.pattern = pattern;
  p.info.playback = playback;
  p.info.forward_W = forward_W;
}

void LiveHub::on_health(const std::string& patient, const NodeReport& r) {
  std::lock_guard lock(m_);
  auto& p = patients_[patient];
  p.info.patient = patient;
  p.nodes[r.node + "/" + r.topic] = r;
}

void LiveHub::on_deadline_missed(const std::string& patient, LiveTrack track, std::uint64_t total) {
  std::lock_guard lock(m_);
  const auto it = patients_.find(patient);
  if (it != patients_.end()) track_of(it->second, track).state.deadline_missed = total;
}

void LiveHub::on_liveliness(const std::string& patient, LiveTrack track, bool alive) {
  std::lock_guard lock(m_);
  const auto it = patients_.find(patient);
  if (it != patients_.end()) track_of(it->second, track).state.alive = alive;
}

LiveTrack LiveHub::preferred_locked(const Patient& p, std::int64_t now_ns) const {
  const auto& l = p.lagged.state;
  return l.present && l.alive && now_ns - l.last_recv_ns < options_.lagged_fresh_ns ? LiveTrack::kLagged
                                                                                    : LiveTrack::kCausal;
}

LiveTrack LiveHub::preferred(const std::string& patient, std::int64_t now_ns) const {
  std::lock_guard lock(m_);
  const auto it = patients_.find(patient);
  return it == patients_.end() ? LiveTrack::kCausal : preferred_locked(it->second, now_ns);
}

std::vector<std::string> LiveHub::live_patients(std::int64_t now_ns) const {
  std::lock_guard lock(m_);
  std::vector<std::string> out;
  for (const auto& [code, p] : patients_) {
    const auto last = std::max(p.causal.state.last_recv_ns, p.lagged.state.last_recv_ns);
    if (p.info.session_open || (last > 0 && now_ns - last < options_.forget_after_ns)) out.push_back(code);
  }
  return out;
}

LiveStatus LiveHub::status(const std::string& patient, std::int64_t now_ns) const {
  std::lock_guard lock(m_);
  const auto it = patients_.find(patient);
  if (it == patients_.end()) {
    LiveStatus s;
    s.patient = patient;
    return s;
  }
  const auto& p = it->second;
  LiveStatus s = p.info;
  s.causal = p.causal.state;
  s.lagged = p.lagged.state;
  for (auto* t : {&s.causal, &s.lagged}) {
    const auto& src = t == &s.causal ? p.causal : p.lagged;
    const auto n = std::count_if(src.recent_recv.begin(), src.recent_recv.end(),
                                 [&](std::int64_t r) { return r >= now_ns - 1'000'000'000; });
    t->rate_hz = static_cast<double>(n);
  }
  s.shown = preferred_locked(p, now_ns);
  const auto& shown = track_of(p, s.shown);
  if (!shown.ring.empty()) s.last = shown.ring.back();
  const auto last = std::max(s.causal.last_recv_ns, s.lagged.last_recv_ns);
  s.online = last > 0 && now_ns - last < options_.offline_after_ns && (s.causal.alive || s.lagged.alive);
  s.offline_since_ns = s.online ? 0 : last;
  for (const auto& [k, r] : p.nodes) s.nodes.push_back(r);
  return s;
}

std::vector<LiveSample> LiveHub::read(const std::string& patient, LiveTrack track, const std::string& session,
                                      std::uint64_t after_seq, std::size_t max, std::uint64_t* missed) const {
  std::lock_guard lock(m_);
  std::vector<LiveSample> out;
  if (missed) *missed = 0;
  const auto it = patients_.find(patient);
  if (it == patients_.end()) return out;
  const auto& ring = track_of(it->second, track).ring;
  bool first = true;
  for (const auto& s : ring) {
    if (s.session != session || s.seq <= after_seq) continue;
    if (first && missed && s.seq > after_seq + 1 && after_seq > 0) *missed = s.seq - after_seq - 1;
    first = false;
    out.push_back(s);
    if (out.size() >= max) break;
  }
  return out;
}

std::optional<LiveSample> LiveHub::newest(const std::string& patient, LiveTrack track) const {
  std::lock_guard lock(m_);
  const auto it = patients_.find(patient);
  if (it == patients_.end()) return std::nullopt;
  const auto& ring = track_of(it->second, track).ring;
  if (ring.empty()) return std::nullopt;
  return ring.back();
}

int LiveHub::watch(const std::string& patient, std::function<void()> wake) {
  std::lock_guard lock(m_);
  const int id = next_watcher_++;
  watchers_[id] = {patient, std::move(wake)};
  return id;
}

void LiveHub::unwatch(int id) {
  std::lock_guard lock(m_);
  watchers_.erase(id);
}

std::size_t LiveHub::watchers() const {
  std::lock_guard lock(m_);
  return watchers_.size();
}

}  // namespace armtrack::portal
