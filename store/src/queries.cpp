// Reading sessions back, adding re-fusion tracks, deleting sessions.
#include <algorithm>
#include <armtrack/store/database.hpp>
#include <chrono>
#include <cmath>

#include "rows.hpp"
#include "schema.hpp"

namespace armtrack::store {
using detail::Statement;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Rate and gaps of a series of measurement times (sorted).
TopicStats stats_of(std::string topic, const std::vector<std::int64_t>& t) {
  TopicStats st;
  st.topic = std::move(topic);
  st.count = static_cast<std::int64_t>(t.size());
  if (t.empty()) return st;
  st.t_first_ns = t.front();
  st.t_last_ns = t.back();
  if (t.size() < 2) return st;
  std::vector<std::int64_t> dt(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) dt[i - 1] = t[i] - t[i - 1];
  st.max_gap_s = static_cast<double>(*std::max_element(dt.begin(), dt.end())) * 1e-9;
  st.rate_hz = static_cast<double>(t.size() - 1) / (static_cast<double>(t.back() - t.front()) * 1e-9);
  auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  const std::int64_t nominal = std::max<std::int64_t>(*mid, 1);
  st.gaps = std::count_if(dt.begin(), dt.end(), [&](std::int64_t d) { return d > 3 * nominal; });
  return st;
}

std::vector<std::int64_t> times(sqlite3* db, const char* sql, std::int64_t id) {
  Statement s(db, sql);
  s.bind(1, id);
  std::vector<std::int64_t> t;
  while (s.step()) t.push_back(s.i64(0));
  return t;
}

}  // namespace

std::vector<SessionRow> Database::list_sessions() const {
  Statement s(
      db_,
      (std::string("SELECT ") + detail::kSessionColumns + " FROM sessions ORDER BY t_start_ns, id").c_str());
  std::vector<SessionRow> out;
  while (s.step()) out.push_back(detail::read_session(s));
  return out;
}

std::optional<SessionRow> Database::session(SessionKey key) const {
  Statement s(db_,
              (std::string("SELECT ") + detail::kSessionColumns + " FROM sessions WHERE id = ?").c_str());
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return detail::read_session(s);
}

std::optional<SessionRow> Database::find_session(const std::string& id) const {
  if (all_digits(id) && id.size() < 18) return session(std::stoll(id));
  Statement s(db_, (std::string("SELECT ") + detail::kSessionColumns +
                    " FROM sessions WHERE session_id = ? OR patient_id || '/' || session_id = ? "
                    "ORDER BY id LIMIT 1")
                       .c_str());
  s.bind(1, id).bind(2, id);
  if (!s.step()) return std::nullopt;
  return detail::read_session(s);
}

std::vector<ImuRecord> Database::imu(SessionKey key, std::int64_t from, std::int64_t to) const {
  Statement s(db_,
              "SELECT * FROM imu_samples WHERE session = ? AND t_meas_ns BETWEEN ? AND ? "
              "ORDER BY t_meas_ns, rowid");
  s.bind(1, key).bind(2, from).bind(3, to);
  std::vector<ImuRecord> out;
  while (s.step()) out.push_back(detail::read_imu(s, 1));
  return out;
}

std::vector<DetectionRecord> Database::detections(SessionKey key, std::int64_t from, std::int64_t to) const {
  Statement s(db_,
              "SELECT * FROM detections WHERE session = ? AND t_exposure_ns BETWEEN ? AND ? "
              "ORDER BY t_exposure_ns, rowid");
  s.bind(1, key).bind(2, from).bind(3, to);
  std::vector<DetectionRecord> out;
  while (s.step()) out.push_back(detail::read_detection(s, 1));
  return out;
}

std::vector<HealthRecord> Database::health(SessionKey key) const {
  Statement s(db_, "SELECT * FROM node_health WHERE session = ? ORDER BY t_ns, rowid");
  s.bind(1, key);
  std::vector<HealthRecord> out;
  while (s.step()) out.push_back(detail::read_health(s, 1));
  return out;
}

std::vector<TrackRow> Database::tracks(SessionKey key) const {
  Statement s(db_,
              "SELECT k.id, k.session, k.name, k.method, k.settings, k.created_ns, "
              "(SELECT count(*) FROM arm_states a WHERE a.track = k.id) "
              "FROM arm_tracks k WHERE k.session = ? ORDER BY k.id");
  s.bind(1, key);
  std::vector<TrackRow> out;
  while (s.step()) out.push_back({s.i64(0), s.i64(1), s.text(2), s.text(3), s.text(4), s.i64(5), s.i64(6)});
  return out;
}

std::optional<TrackRow> Database::track(SessionKey key, const std::string& name) const {
  auto all = tracks(key);
  if (all.empty()) return std::nullopt;
  if (name.empty()) {
    // The newest re-fusion, else "live": the fixed-lag track is there for whoever names it.
    for (auto it = all.rbegin(); it != all.rend(); ++it)
      if (it->name != "lagged") return *it;
    return all.back();
  }
  for (auto& t : all)
    if (t.name == name) return t;
  return std::nullopt;
}

std::vector<ArmStateRecord> Database::arm_states(std::int64_t track_id, std::int64_t from,
                                                 std::int64_t to) const {
  Statement s(db_,
              "SELECT * FROM arm_states WHERE track = ? AND t_meas_ns BETWEEN ? AND ? "
              "ORDER BY t_meas_ns, rowid");
  s.bind(1, track_id).bind(2, from).bind(3, to);
  std::vector<ArmStateRecord> out;
  while (s.step()) out.push_back(detail::read_arm_state(s, 1));
  return out;
}

std::vector<TopicStats> Database::topic_stats(SessionKey key) const {
  std::vector<TopicStats> out;
  out.push_back(stats_of("ImuSample", times(db_,
                                            "SELECT t_meas_ns FROM imu_samples WHERE session = ? "
                                            "ORDER BY t_meas_ns",
                                            key)));
  out.push_back(stats_of("Detection", times(db_,
                                            "SELECT t_exposure_ns FROM detections WHERE session = ? "
                                            "ORDER BY t_exposure_ns",
                                            key)));
  for (const auto& t : tracks(key))
    out.push_back(stats_of("ArmState:" + t.name, times(db_,
                                                       "SELECT t_meas_ns FROM arm_states WHERE track = ? "
                                                       "ORDER BY t_meas_ns",
                                                       t.id)));
  out.push_back(stats_of("NodeHealth", times(db_,
                                             "SELECT t_ns FROM node_health WHERE session = ? "
                                             "ORDER BY t_ns",
                                             key)));
  return out;
}

std::int64_t Database::add_track(SessionKey key, const std::string& name, const std::string& method,
                                 const std::string& settings, const std::vector<ArmStateRecord>& rows) {
  if (!session(key)) throw StoreError(path_.string() + ": no session " + std::to_string(key));
  detail::Transaction tx(db_);
  Statement t(db_,
              "INSERT INTO arm_tracks (session, name, method, settings, created_ns) "
              "VALUES (?, ?, ?, ?, ?)");
  t.bind(1, key).bind(2, name).bind(3, method).bind(4, settings).bind(5, now_ns());
  t.run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  Statement ins(db_, detail::kInsertArmState);
  for (const auto& r : rows) detail::insert(ins, id, r);
  tx.commit();
  return id;
}

bool Database::delete_session(SessionKey key) {
  detail::Transaction tx(db_);
  Statement del(db_, "DELETE FROM sessions WHERE id = ?");
  del.bind(1, key);
  del.run();
  if (sqlite3_changes(db_) == 0) return false;
  for (const char* sql :
       {"DELETE FROM imu_samples WHERE session = ?", "DELETE FROM detections WHERE session = ?",
        "DELETE FROM node_health WHERE session = ?",
        "DELETE FROM arm_states WHERE track IN "
        "(SELECT id FROM arm_tracks WHERE session = ?)",
        "DELETE FROM arm_tracks WHERE session = ?"}) {
    Statement s(db_, sql);
    s.bind(1, key);
    s.run();
  }
  tx.commit();
  return true;
}

}  // namespace armtrack::store
