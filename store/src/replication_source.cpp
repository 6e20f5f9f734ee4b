// The home's side of replication: manifests and row batches read from the home's store.
#include <armtrack/store/replication.hpp>

#include <chrono>

#include "replication_common.hpp"
#include "sqlite_util.hpp"

namespace armtrack::store {
using detail::now_ns;
using detail::Statement;
using detail::Value;

namespace {

Value int_value(std::int64_t v) {
  Value x;
  x.type = Value::kInt;
  x.i = v;
  return x;
}

OpenOptions source_options() {
  OpenOptions o;
  o.create = false;
  o.check = IntegrityCheck::kNone;  // the recorder's own open checked it; a link restart must be quick
  o.recover_open_sessions = false;  // the recorder owns the sessions' state
  return o;
}

SessionStatus status_of(const std::string& s) {
  if (s == "complete") return SessionStatus::kComplete;
  if (s == "interrupted") return SessionStatus::kInterrupted;
  return SessionStatus::kOpen;
}

}  // namespace

struct ReplicationSource::Impl {
  Database db;
  explicit Impl(const std::filesystem::path& file) : db(file, source_options()) {}
  sqlite3* h() const { return db.handle(); }
};

ReplicationSource::ReplicationSource(const std::filesystem::path& file)
    : impl_(std::make_unique<Impl>(file)) {}
ReplicationSource::~ReplicationSource() = default;

std::vector<SessionKey> ReplicationSource::unconfirmed() {
  Statement s(impl_->h(), R"sql(
    SELECT s.id FROM sessions s
    WHERE NOT EXISTS (SELECT 1 FROM link_outbound o WHERE o.session = s.id)
       OR EXISTS (SELECT 1 FROM arm_tracks k WHERE k.session = s.id AND NOT EXISTS
                   (SELECT 1 FROM link_outbound o WHERE o.session = s.id AND o.stream = 'arm:' || k.name))
    ORDER BY s.t_start_ns, s.id)sql");
  std::vector<SessionKey> out;
  while (s.step()) out.push_back(s.i64(0));
  return out;
}

Manifest ReplicationSource::manifest(SessionKey key, bool digests) {
  sqlite3* db = impl_->h();
  Manifest m;
  const auto session =
      detail::select_rows(db, "SELECT rowid, * FROM sessions WHERE id = ?", {int_value(key)}, {"id"});
  if (session.rows.empty())
    throw StoreError(impl_->db.path().string() + ": no session " + std::to_string(key));
  const auto& cols = session.columns;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const auto& v = session.rows[0][c];
    if (cols[c] == "patient_id") m.patient_id = v.text;
    if (cols[c] == "session_id") m.session_id = v.text;
    if (cols[c] == "status") m.status = status_of(v.text);
  }
  m.session_row = detail::encode_rows(session, 0);
  const auto tracks = detail::select_rows(db, "SELECT rowid, * FROM arm_tracks WHERE session = ? ORDER BY id",
                                          {int_value(key)}, {"id", "session"});
  m.track_rows = detail::encode_rows(tracks, 0);
  m.final = m.status != SessionStatus::kOpen;
  for (const auto& stream : detail::session_streams(db, key)) {
    if (digests && m.final) {
      m.streams.push_back(detail::digest(db, key, stream));
      continue;
    }
    const auto t = detail::stream_table(stream);
    std::int64_t owner = key;
    if (t->track) owner = detail::track_id(db, key, t->track_name).value_or(-1);
    Statement s(db, (std::string("SELECT count(*), coalesce(max(rowid), 0) FROM ") + t->table + " WHERE " +
                     t->key_column + " = ?")
                        .c_str());
    s.bind(1, owner);
    s.step();
    m.streams.push_back({stream, s.i64(0), 0, s.i64(1)});
  }
  if (!digests) m.final = false;  // a final manifest always carries checksums
  return m;
}

RowBatch ReplicationSource::read(SessionKey key, const std::string& stream, std::int64_t after,
                                 std::int64_t upto, std::size_t max_rows, std::size_t max_bytes) {
  RowBatch b;
  b.after = after;
  b.last = after;
  const auto t = detail::stream_table(stream);
  if (!t) throw StoreError("no stream '" + stream + "' (expected imu, detection, health or arm:<track>)");
  std::int64_t owner = key;
  if (t->track) {
    const auto id = detail::track_id(impl_->h(), key, t->track_name);
    if (!id) return b;
    owner = *id;
  }
  // The rowid range first (NOT INDEXED): rows are appended, so a stream's rows after a cursor are a
  // range of the table's rowids, whatever the session index would say.
  const auto rs = detail::select_rows(
      impl_->h(),
      std::string("SELECT rowid, * FROM ") + t->table + " NOT INDEXED WHERE rowid > ? AND rowid <= ? AND " +
          t->key_column + " = ? ORDER BY rowid LIMIT ?",
      {int_value(after), int_value(upto), int_value(owner), int_value(static_cast<std::int64_t>(max_rows))},
      {t->key_column}, max_bytes);
  if (rs.rows.empty()) return b;
  b.rows = static_cast<std::uint32_t>(rs.rows.size());
  b.last = rs.cursors.back();
  b.bytes = detail::encode_rows(rs, after);
  return b;
}

void ReplicationSource::confirm(SessionKey key, const Manifest& m) {
  sqlite3* db = impl_->h();
  detail::Transaction tx(db);
  Statement s(
      db,
      "INSERT INTO link_outbound (session, stream, rows, last, t_confirmed_ns) VALUES (?, ?, ?, ?, ?) "
      "ON CONFLICT (session, stream) DO UPDATE SET rows = excluded.rows, last = excluded.last, "
      "t_confirmed_ns = excluded.t_confirmed_ns");
  const std::int64_t t = now_ns();
  for (const auto& d : m.streams) {
    s.bind(1, key).bind(2, d.stream).bind(3, d.rows).bind(4, d.last).bind(5, t);
    s.run();
  }
  tx.commit();
}

std::map<SessionKey, std::int64_t> ReplicationSource::confirmed() {
  Statement s(impl_->h(), "SELECT session, max(t_confirmed_ns) FROM link_outbound GROUP BY session");
  std::map<SessionKey, std::int64_t> out;
  while (s.step()) out[s.i64(0)] = s.i64(1);
  return out;
}

}  // namespace armtrack::store
