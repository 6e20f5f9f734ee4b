// The hospital's side of replication: manifests and row batches applied into its store, each batch
// with its stream's mark in the same transaction.
#include <armtrack/store/replication.hpp>
#include <armtrack/store/session_writer.hpp>

#include <algorithm>
#include <chrono>
#include <set>

#include "replication_common.hpp"
#include "sqlite_util.hpp"

namespace armtrack::store {
using detail::now_ns;
using detail::RowSet;
using detail::Statement;
using detail::Value;

namespace {

Database open_sink(const std::filesystem::path& file, std::optional<RecorderLock>& lock) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  lock = RecorderLock::try_acquire(file);
  if (!lock)
    throw StoreError("another recorder is writing into " + file.string() + " (it holds " + file.string() +
                     ".lock); stop it or give the hospital its own store");
  OpenOptions o;
  o.caller_holds_recorder_lock = true;
  o.recover_open_sessions = false;  // a session's state is the home's, sent in its manifests
  return Database(file, o);
}

// "INSERT INTO t (c1, ...) VALUES (?, ...) ON CONFLICT (conflict) DO UPDATE SET c1 = excluded.c1, ...".
std::string upsert_sql(const char* table, const std::vector<std::string>& cols, const std::string& conflict,
                       const std::string& extra_col) {
  std::string names, marks, sets;
  for (const auto& c : cols) {
    names += (names.empty() ? "" : ", ") + c;
    marks += marks.empty() ? "?" : ", ?";
    sets += (sets.empty() ? "" : ", ") + c + " = excluded." + c;
  }
  if (!extra_col.empty()) {
    names += ", " + extra_col;
    marks += ", ?";
  }
  return std::string("INSERT INTO ") + table + " (" + names + ") VALUES (" + marks + ") ON CONFLICT (" +
         conflict + ") DO UPDATE SET " + sets;
}

void bind_row(Statement& s, const std::vector<Value>& row) {
  for (std::size_t c = 0; c < row.size(); ++c) detail::bind_value(s.get(), static_cast<int>(c) + 1, row[c]);
}

// The columns of a row set must be those of the table here (but the key column): a store of another
// schema version is refused in plain words instead of being copied with columns lost.
std::string column_mismatch(sqlite3* db, const char* table, const char* key_column,
                            const std::vector<std::string>& theirs) {
  auto ours = detail::table_columns(db, table);
  ours.erase(std::remove(ours.begin(), ours.end(), std::string(key_column)), ours.end());
  std::set<std::string> a(ours.begin(), ours.end()), b(theirs.begin(), theirs.end());
  if (a == b) return {};
  std::string missing, extra;
  for (const auto& c : b)
    if (!a.count(c)) missing += " " + c;
  for (const auto& c : a)
    if (!b.count(c)) extra += " " + c;
  return std::string("the home's ") + table + " has other columns than this store's" +
         (missing.empty() ? "" : " (only the home has:" + missing + ")") +
         (extra.empty() ? "" : " (only this store has:" + extra + ")") +
         ": the two armtrack versions differ; upgrade the older one";
}

}  // namespace

struct ReplicationSink::Impl {
  std::optional<RecorderLock> lock;
  Database db;
  std::map<std::pair<std::string, std::string>, SessionKey> keys;
  explicit Impl(const std::filesystem::path& file) : db(open_sink(file, lock)) {}
  sqlite3* h() const { return db.handle(); }

  std::optional<SessionKey> key_of(const std::string& patient, const std::string& session) {
    if (auto it = keys.find({patient, session}); it != keys.end()) return it->second;
    Statement s(h(), "SELECT id FROM sessions WHERE patient_id = ? AND session_id = ?");
    s.bind(1, patient).bind(2, session);
    if (!s.step()) return std::nullopt;
    return keys[{patient, session}] = s.i64(0);
  }
  SessionKey upsert_session(const Manifest& m);
  void upsert_tracks(SessionKey key, const Manifest& m);
  std::vector<StreamMark> marks(SessionKey key);
  StreamMark mark(SessionKey key, const std::string& stream);
  void set_mark(SessionKey key, const StreamMark& m);
  void empty_stream(SessionKey key, const std::string& stream);
  BatchResult apply_one(const Incoming& in);
};

SessionKey ReplicationSink::Impl::upsert_session(const Manifest& m) {
  const RowSet rs = detail::decode_rows(m.session_row.data(), m.session_row.size(), 0);
  if (rs.rows.size() != 1) throw StoreError("malformed manifest: expected one session row");
  if (auto why = column_mismatch(h(), "sessions", "id", rs.columns); !why.empty()) throw StoreError(why);
  Statement s(h(), upsert_sql("sessions", rs.columns, "patient_id, session_id", "").c_str());
  bind_row(s, rs.rows[0]);
  s.run();
  keys.erase({m.patient_id, m.session_id});
  const auto key = key_of(m.patient_id, m.session_id);
  if (!key) throw StoreError("the manifest's session row does not name patient " + m.patient_id);
  return *key;
}

void ReplicationSink::Impl::upsert_tracks(SessionKey key, const Manifest& m) {
  const RowSet rs = detail::decode_rows(m.track_rows.data(), m.track_rows.size(), 0);
  if (rs.rows.empty()) return;
  auto cols = rs.columns;
  if (auto why = column_mismatch(h(), "arm_tracks", "id",
                                 [&] {
                                   auto c = cols;
                                   c.push_back("session");
                                   return c;
                                 }());
      !why.empty())
    throw StoreError(why);
  Statement s(h(), upsert_sql("arm_tracks", cols, "session, name", "session").c_str());
  for (const auto& row : rs.rows) {
    bind_row(s, row);
    s.bind(static_cast<int>(row.size()) + 1, key);
    s.run();
  }
}

StreamMark ReplicationSink::Impl::mark(SessionKey key, const std::string& stream) {
  Statement s(h(), "SELECT home_cursor, rows FROM link_inbound WHERE session = ? AND stream = ?");
  s.bind(1, key).bind(2, stream);
  if (!s.step()) return {stream, 0, 0};
  return {stream, s.i64(0), s.i64(1)};
}

std::vector<StreamMark> ReplicationSink::Impl::marks(SessionKey key) {
  Statement s(h(), "SELECT stream, home_cursor, rows FROM link_inbound WHERE session = ? ORDER BY stream");
  s.bind(1, key);
  std::vector<StreamMark> out;
  while (s.step()) out.push_back({s.text(0), s.i64(1), s.i64(2)});
  return out;
}

void ReplicationSink::Impl::set_mark(SessionKey key, const StreamMark& m) {
  Statement s(h(),
              "INSERT INTO link_inbound (session, stream, home_cursor, rows) VALUES (?, ?, ?, ?) "
              "ON CONFLICT (session, stream) DO UPDATE SET home_cursor = excluded.home_cursor, "
              "rows = excluded.rows");
  s.bind(1, key).bind(2, m.stream).bind(3, m.cursor).bind(4, m.rows);
  s.run();
}

void ReplicationSink::Impl::empty_stream(SessionKey key, const std::string& stream) {
  const auto t = detail::stream_table(stream);
  if (!t) return;
  std::int64_t owner = key;
  if (t->track) owner = detail::track_id(h(), key, t->track_name).value_or(-1);
  Statement s(h(), (std::string("DELETE FROM ") + t->table + " WHERE " + t->key_column + " = ?").c_str());
  s.bind(1, owner);
  s.run();
  set_mark(key, {stream, 0, 0});
}

ReplicationSink::ReplicationSink(const std::filesystem::path& file) : impl_(std::make_unique<Impl>(file)) {}
ReplicationSink::~ReplicationSink() = default;

ReplicationSink::ManifestResult ReplicationSink::apply(const Manifest& m) {
  sqlite3* db = impl_->h();
  detail::Transaction tx(db);
  ManifestResult r;
  r.key = impl_->upsert_session(m);
  impl_->upsert_tracks(r.key, m);
  Statement state(db, "SELECT state FROM link_sessions WHERE session = ?");
  state.bind(1, r.key);
  const bool was_complete = state.step() && state.text(0) == "complete";
  Statement home(
      db,
      "INSERT INTO link_inbound (session, stream, home_rows, home_last, home_checksum) "
      "VALUES (?, ?, ?, ?, ?) ON CONFLICT (session, stream) DO UPDATE SET home_rows = "
      "excluded.home_rows, home_last = excluded.home_last, home_checksum = excluded.home_checksum");
  bool all_here = true, changed = false;
  for (const auto& d : m.streams) {
    const StreamMark mk = impl_->mark(r.key, d.stream);
    Statement prev(db, "SELECT home_rows, home_checksum FROM link_inbound WHERE session = ? AND stream = ?");
    prev.bind(1, r.key).bind(2, d.stream);
    changed |= !prev.step() || prev.i64(0) != d.rows || static_cast<std::uint64_t>(prev.i64(1)) != d.checksum;
    home.bind(1, r.key).bind(2, d.stream).bind(3, d.rows).bind(4, d.last);
    home.bind(5, static_cast<std::int64_t>(d.checksum));
    home.run();
    r.outstanding += std::max<std::int64_t>(0, d.rows - mk.rows);
    all_here &= mk.rows == d.rows && mk.cursor >= d.last;
  }
  if (m.final && all_here && !(was_complete && !changed)) {
    r.verdict = Verdict::kComplete;
    for (const auto& d : m.streams) {
      const StreamDigest here = detail::digest(db, r.key, d.stream);
      if (here.rows == d.rows && here.checksum == d.checksum) continue;
      r.verdict = Verdict::kMismatch;
      r.resend.push_back(d.stream);
      r.detail += (r.detail.empty() ? "" : "; ") + d.stream + ": " + std::to_string(here.rows) +
                  " rows here, " + std::to_string(d.rows) + " at the home, checksums " +
                  (here.checksum == d.checksum ? "equal" : "differ");
      impl_->empty_stream(r.key, d.stream);
      r.outstanding += d.rows;
    }
  } else if (m.final && all_here) {
    r.verdict = Verdict::kComplete;  // checked before, and the home's totals are unchanged
  }
  const bool complete = r.verdict == Verdict::kComplete;
  Statement ls(db,
               "INSERT INTO link_sessions (session, state, home_final, t_update_ns, t_complete_ns) "
               "VALUES (?, ?, ?, ?, ?) ON CONFLICT (session) DO UPDATE SET state = excluded.state, "
               "home_final = excluded.home_final, t_update_ns = excluded.t_update_ns, t_complete_ns = "
               "CASE WHEN excluded.state = 'complete' AND link_sessions.state = 'complete' "
               "THEN link_sessions.t_complete_ns ELSE excluded.t_complete_ns END");
  const std::int64_t t = now_ns();
  ls.bind(1, r.key).bind(2, std::string(complete ? "complete" : "catching-up"));
  ls.bind(3, std::int64_t{m.final}).bind(4, t).bind(5, complete ? t : std::int64_t{0});
  ls.run();
  r.marks = impl_->marks(r.key);
  tx.commit();
  return r;
}

ReplicationSink::BatchResult ReplicationSink::Impl::apply_one(const Incoming& in) {
  BatchResult r;
  r.mark.stream = in.stream;
  const auto key = key_of(in.patient_id, in.session_id);
  const auto t = detail::stream_table(in.stream);
  auto refuse = [&](std::string why) {
    r.stored = false;
    r.error = std::move(why);
    return r;
  };
  if (!key) return refuse("session " + in.session_id + " is not known here yet (its manifest comes first)");
  if (!t) return refuse("no stream '" + in.stream + "'");
  std::int64_t owner = *key;
  if (t->track) {
    const auto id = detail::track_id(h(), *key, t->track_name);
    if (!id) return refuse("session " + in.session_id + " has no track '" + t->track_name + "' here yet");
    owner = *id;
  }
  r.mark = mark(*key, in.stream);
  if (in.batch.after > r.mark.cursor)
    return refuse(in.stream + " of " + in.session_id + " continues from cursor " +
                  std::to_string(in.batch.after) + " but only " + std::to_string(r.mark.cursor) +
                  " is here (a batch before it was lost)");
  if (in.batch.last <= r.mark.cursor) return r;  // all of it is here already
  if (in.batch.rows == 0 && in.batch.bytes.empty()) {
    // The home has nothing more up to `last` (rows it no longer has): the mark moves on; the final
    // manifest's checksums say whether the copy is right.
    r.mark.cursor = in.batch.last;
    set_mark(*key, r.mark);
    return r;
  }
  RowSet rs;
  try {
    rs = detail::decode_rows(in.batch.bytes.data(), in.batch.bytes.size(), in.batch.after);
  } catch (const StoreError& e) {
    return refuse(e.what());
  }
  if (auto why = column_mismatch(h(), t->table, t->key_column, rs.columns); !why.empty()) return refuse(why);
  std::string names = t->key_column, marks = "?";
  for (const auto& c : rs.columns) {
    names += ", " + c;
    marks += ", ?";
  }
  Statement ins(h(),
                (std::string("INSERT INTO ") + t->table + " (" + names + ") VALUES (" + marks + ")").c_str());
  for (std::size_t i = 0; i < rs.rows.size(); ++i) {
    if (rs.cursors[i] <= r.mark.cursor) continue;
    ins.bind(1, owner);
    for (std::size_t c = 0; c < rs.columns.size(); ++c)
      detail::bind_value(ins.get(), static_cast<int>(c) + 2, rs.rows[i][c]);
    ins.run();
    ++r.rows_added;
  }
  r.mark.cursor = std::max(r.mark.cursor, in.batch.last);
  r.mark.rows += r.rows_added;
  set_mark(*key, r.mark);
  return r;
}

std::vector<ReplicationSink::BatchResult> ReplicationSink::apply(const std::vector<Incoming>& batches) {
  std::vector<BatchResult> out;
  if (batches.empty()) return out;
  detail::Transaction tx(impl_->h());
  for (const auto& b : batches) out.push_back(impl_->apply_one(b));
  Statement u(impl_->h(), "UPDATE link_sessions SET t_update_ns = ? WHERE session = ?");
  const std::int64_t t = now_ns();
  for (const auto& b : batches)
    if (const auto key = impl_->key_of(b.patient_id, b.session_id)) {
      u.bind(1, t).bind(2, *key);
      u.run();
    }
  tx.commit();
  return out;
}

std::vector<StreamMark> ReplicationSink::marks(const std::string& patient_id, const std::string& session_id) {
  const auto key = impl_->key_of(patient_id, session_id);
  return key ? impl_->marks(*key) : std::vector<StreamMark>{};
}

}  // namespace armtrack::store
