#include <armtrack/dds/clock.hpp>
#include <armtrack/portal/sync.hpp>
#include <armtrack/store/metrics.hpp>
#include <armtrack/store/refusion.hpp>

#include <chrono>
#include <cstdio>
#include <map>

namespace armtrack::portal {

namespace {

SessionSummary basic(const store::SessionRow& r) {
  SessionSummary s;
  s.patient = r.meta.patient_id;
  s.session_id = r.meta.session_id;
  s.store_key = r.key;
  s.t_start_ns = r.meta.t_start_ns;
  s.t_end_ns = r.meta.t_end_ns;
  s.status = store::to_string(r.status);
  s.pattern = r.meta.pattern;
  s.t_last_sample_ns = r.t_last_sample_ns;
  const auto end = r.meta.t_end_ns > 0 ? r.meta.t_end_ns : r.t_last_sample_ns;
  s.duration_s = end > r.meta.t_start_ns ? static_cast<double>(end - r.meta.t_start_ns) * 1e-9 : 0.0;
  return s;
}

void add_figures(SessionSummary& s, const store::SessionData& d) {
  const auto m = store::compute_metrics(d.states);
  const auto q = store::data_quality(d.states, d.detections, d.imu);
  s.has_metrics = true;
  s.track = d.track;
  s.elbow_rom_deg = m.session.elbow_flexion_rom_deg;
  s.elbow_max_deg = m.session.elbow_flexion_max_deg;
  s.shoulder_range_deg = m.session.shoulder_elevation_range_deg;
  s.shoulder_max_deg = m.session.shoulder_elevation_max_deg;
  s.sparc = m.session.sparc;
  s.ldlj = m.session.ldlj;
  s.fraction_vision = q.fraction_vision;
  s.fraction_occluded = q.fraction_occluded;
  s.fraction_inertial = q.fraction_inertial;
  s.repetitions = static_cast<int>(m.repetitions.size());
  s.wrist_path_m = m.session.wrist_path_length_m;
  s.peak_speed_mps = m.session.peak_speed_mps;
}

// The track the figures come from, as `sessions report` picks it (a smoothed re-fusion when one can
// be made); the newest track when the store cannot be written or smoothing is off.
std::string figures_track(StoreAccess& store, store::SessionKey key, bool smooth, std::string& problem) {
  if (!smooth) return "";
  std::string track;
  try {
    store.write([&](store::Database& db) {
      std::optional<store::RefusionResult> made;
      std::string why_not;
      track = store::report_track(db, key, &made, &why_not);
      if (!why_not.empty()) problem = "no smoothed track (" + why_not + ")";
    });
  } catch (const std::exception& e) {
    problem = std::string("no smoothed track (") + e.what() + ")";
    track = "";
  }
  return track;
}

}  // namespace

SyncResult sync_index(Index& index, StoreAccess& store, const SyncOptions& options, std::int64_t now_ns) {
  SyncResult result;
  if (!store.exists()) {
    result.problems.push_back("there is no session store at " + store.path().string() + " yet");
    return result;
  }
  std::vector<store::SessionRow> rows;
  store.read([&](const store::Database& db) { rows = db.list_sessions(); });
  std::map<std::pair<std::string, std::string>, SessionSummary> marks;
  for (auto& m : index.sync_marks()) marks[{m.patient, m.session_id}] = m;
  std::vector<SessionSummary> need_figures;
  for (const auto& r : rows) {
    if (r.meta.playback) continue;  // a replay of a recording, not a new session
    const auto it = marks.find({r.meta.patient_id, r.meta.session_id});
    auto s = basic(r);
    const bool same = it != marks.end() && it->second.t_last_sample_ns == s.t_last_sample_ns &&
                      it->second.status == s.status && it->second.store_key == s.store_key;
    if (same && (it->second.has_metrics || s.status == "open")) {
      ++result.unchanged;
      continue;
    }
    if (!same) {
      index.ensure_patient(s.patient, now_ns);
      index.upsert_session(s);
      ++(it == marks.end() ? result.added : result.updated);
    }
    if (s.status != "open") need_figures.push_back(s);
  }
  for (auto& s : need_figures) {
    std::string problem;
    try {
      const auto track = figures_track(store, s.store_key, options.smooth, problem);
      store::SessionData data;
      store.read([&](const store::Database& db) { data = store::load_session(db, s.store_key, track); });
      add_figures(s, data);
      index.upsert_session(s);
      ++result.updated;
    } catch (const std::exception& e) {
      problem = e.what();
    }
    if (!problem.empty())
      result.problems.push_back("session " + s.patient + "/" + s.session_id + ": " + problem);
  }
  return result;
}

Syncer::Syncer(Index& index, StoreAccess& store, SyncOptions options)
    : index_(index), store_(store), options_(options), thread_([this] { loop(); }) {}

Syncer::~Syncer() {
  {
    std::lock_guard lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

SyncResult Syncer::run_now() {
  std::lock_guard pass(pass_m_);
  return sync_index(index_, store_, options_, dds::now_ns());
}

void Syncer::loop() {
  std::unique_lock lock(m_);
  while (!stop_) {
    lock.unlock();
    try {
      const auto r = run_now();
      for (const auto& p : r.problems) std::fprintf(stderr, "armtrack portal: sync: %s\n", p.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "armtrack portal: sync of the index from the store failed: %s\n", e.what());
    }
    lock.lock();
    cv_.wait_for(lock, options_.interval, [&] { return stop_; });
  }
}

}  // namespace armtrack::portal
