#include "replication_common.hpp"

#include <algorithm>

#include "sqlite_util.hpp"

namespace armtrack::store::detail {

std::optional<StreamTable> stream_table(const std::string& stream) {
  if (stream == "imu") return StreamTable{"imu_samples", "session", false, {}};
  if (stream == "detection") return StreamTable{"detections", "session", false, {}};
  if (stream == "health") return StreamTable{"node_health", "session", false, {}};
  if (stream.rfind("arm:", 0) == 0 && stream.size() > 4)
    return StreamTable{"arm_states", "track", true, stream.substr(4)};
  return std::nullopt;
}

std::vector<std::string> session_streams(sqlite3* db, SessionKey key) {
  std::vector<std::string> out = {"imu", "detection", "health"};
  Statement s(db, "SELECT name FROM arm_tracks WHERE session = ? ORDER BY id");
  s.bind(1, key);
  while (s.step()) out.push_back("arm:" + s.text(0));
  return out;
}

std::optional<std::int64_t> track_id(sqlite3* db, SessionKey key, const std::string& name) {
  Statement s(db, "SELECT id FROM arm_tracks WHERE session = ? AND name = ?");
  s.bind(1, key).bind(2, name);
  if (!s.step()) return std::nullopt;
  return s.i64(0);
}

std::vector<std::string> table_columns(sqlite3* db, const char* table) {
  Statement s(db, (std::string("PRAGMA table_info(") + table + ")").c_str());
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.text(1));
  return out;
}

namespace {

std::size_t value_size(const Value& v) {
  return v.type == Value::kText ? v.text.size() + 2 : v.type == Value::kNull ? 1 : 9;
}

// Columns of the current row to keep: every result column after the rowid but those in `skip`.
std::vector<int> kept_columns(sqlite3_stmt* s, const std::vector<std::string>& skip,
                              std::vector<std::string>& names) {
  std::vector<int> keep;
  for (int c = 1; c < sqlite3_column_count(s); ++c) {
    const std::string name = sqlite3_column_name(s, c);
    if (std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
    keep.push_back(c);
    names.push_back(name);
  }
  return keep;
}

}  // namespace

RowSet select_rows(sqlite3* db, const std::string& sql, const std::vector<Value>& params,
                   const std::vector<std::string>& skip, std::size_t max_bytes) {
  Statement s(db, sql.c_str());
  for (std::size_t i = 0; i < params.size(); ++i) bind_value(s.get(), static_cast<int>(i) + 1, params[i]);
  RowSet rs;
  std::vector<int> keep = kept_columns(s.get(), skip, rs.columns);
  std::size_t bytes = 0;
  while (bytes < max_bytes && s.step()) {
    rs.cursors.push_back(s.i64(0));
    std::vector<Value> row;
    row.reserve(keep.size());
    for (int c : keep) {
      row.push_back(column_value(s.get(), c));
      bytes += value_size(row.back());
    }
    rs.rows.push_back(std::move(row));
  }
  return rs;
}

StreamDigest digest(sqlite3* db, SessionKey key, const std::string& stream) {
  StreamDigest d;
  d.stream = stream;
  const auto t = stream_table(stream);
  if (!t) return d;
  std::int64_t owner = key;
  if (t->track) {
    const auto id = track_id(db, key, t->track_name);
    if (!id) return d;
    owner = *id;
  }
  Statement s(db, (std::string("SELECT rowid, * FROM ") + t->table + " WHERE " + t->key_column +
                   " = ? ORDER BY rowid")
                      .c_str());
  s.bind(1, owner);
  std::vector<std::string> names;
  const std::vector<int> keep = kept_columns(s.get(), {t->key_column}, names);
  const std::vector<int> order = name_order(names);
  std::vector<Value> row(keep.size());
  while (s.step()) {
    for (std::size_t i = 0; i < keep.size(); ++i) row[i] = column_value(s.get(), keep[i]);
    d.checksum += row_hash(row, order);
    ++d.rows;
    d.last = std::max(d.last, s.i64(0));
  }
  return d;
}

}  // namespace armtrack::store::detail
