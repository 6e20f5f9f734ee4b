// Opening a store: refuse what is not ours, create what is missing, recover what a crash left open.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <armtrack/store/database.hpp>
#include <armtrack/version.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "schema.hpp"
#include "sqlite_util.hpp"

namespace armtrack::store {
namespace fs = std::filesystem;
using detail::Statement;

const char* to_string(SessionStatus status) {
  switch (status) {
    case SessionStatus::kOpen:
      return "open";
    case SessionStatus::kComplete:
      return "complete";
    case SessionStatus::kInterrupted:
      return "interrupted";
    case SessionStatus::kIncomplete:
      return "incomplete";
  }
  return "?";
}

fs::path default_db_path() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg && *xdg && fs::path(xdg).is_absolute()) return fs::path(xdg) / "armtrack" / "sessions.db";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : ".") / ".local" / "share" / "armtrack" / "sessions.db";
}

namespace {

std::string refusal(const fs::path& file, const std::string& why) {
  return "refusing to use " + file.string() + ": " + why + "; the file was left unchanged";
}

std::string damaged(const fs::path& file, const std::string& found) {
  return "the session store " + file.string() + " is damaged (SQLite's check found: " + found +
         "). Nothing was changed; recording into it is refused. 'armtrack sessions list --db " +
         file.string() + "' shows what can still be read and 'armtrack sessions export ID --db " +
         file.string() + "' recovers the readable samples of a session";
}

// The first 16 bytes of every SQLite 3 database file (sqlite.org/fileformat.html, 1.3).
constexpr char kSqliteMagic[] = "SQLite format 3";

// Checks the file header before SQLite sees the file: a text file, an image, ... is refused here.
void check_magic(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw StoreError("cannot read " + file.string() + ": " + std::strerror(errno));
  char head[16] = {};
  in.read(head, sizeof head);
  if (in.gcount() < 16 || std::memcmp(head, kSqliteMagic, 16) != 0)
    throw StoreError(refusal(file, "expected an SQLite 3 database (header 'SQLite format 3'), got " +
                                       std::to_string(fs::file_size(file)) + " bytes of something else"));
}

}  // namespace

Database::Database(const fs::path& file, const OpenOptions& options) : path_(file) {
  std::error_code ec;
  const bool exists = fs::exists(file, ec);
  if (exists && !fs::is_regular_file(file, ec)) throw StoreError(refusal(file, "expected a regular file"));
  const bool empty = exists && fs::file_size(file, ec) == 0;
  if (exists && !empty) check_magic(file);
  if (!exists) {
    if (!options.create || options.read_only)
      throw StoreError("no session store at " + file.string() + " (expected an armtrack sessions.db)");
    if (file.has_parent_path()) {
      fs::create_directories(file.parent_path(), ec);
      if (ec)
        throw StoreError("cannot create the folder " + file.parent_path().string() +
                         " for the store: " + ec.message());
    }
  }
  int flags = options.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (!exists) flags |= SQLITE_OPEN_CREATE;
  // Serialized mode: SessionWriter::open_session reads on the writer's connection from the caller's
  // thread while the writer thread may be inside a batch; with NOMUTEX that interleaving corrupted
  // the file (a writer opening 18 sessions while writing left btree pages malformed).
  flags |= SQLITE_OPEN_FULLMUTEX;
  const int rc = sqlite3_open_v2(file.c_str(), &db_, flags, nullptr);
  try {
    if (rc != SQLITE_OK)
      throw StoreError("cannot open " + file.string() + ": " +
                       (db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc)) +
                       "; check that the file and its folder exist and are writable");
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, options.busy_timeout_ms);
    if (exists && !empty) check_existing(options);
    if (!options.read_only) prepare_schema(options);
    if (!options.read_only && options.recover_open_sessions &&
        (options.caller_holds_recorder_lock || !RecorderLock::held_by_other(file)))
      recover_open_sessions();
  } catch (...) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw;
  }
}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

Database::Database(Database&& o) noexcept : path_(std::move(o.path_)), db_(o.db_), recovered_(o.recovered_) {
  o.db_ = nullptr;
}

Database& Database::operator=(Database&& o) noexcept {
  if (this != &o) {
    if (db_) sqlite3_close_v2(db_);
    path_ = std::move(o.path_);
    db_ = o.db_;
    recovered_ = o.recovered_;
    o.db_ = nullptr;
  }
  return *this;
}

void Database::exec(const std::string& sql) { detail::exec(db_, sql.c_str()); }

// application_id and user_version are read through SQLite (not from the raw header): in WAL mode
// the newest header may still be in the -wal file.
void Database::check_existing(const OpenOptions& options) {
  std::int64_t app = 0, version = 0, tables = 0;
  try {
    app = detail::query_int(db_, "PRAGMA application_id");
    version = detail::query_int(db_, "PRAGMA user_version");
    tables = detail::query_int(db_, "SELECT count(*) FROM sqlite_master");
  } catch (const StoreError& e) {
    throw DamagedStoreError(damaged(path_, e.what()));
  }
  if (app == 0 && tables == 0) return;  // an empty SQLite file: nothing to lose, initialised below
  if (app != kApplicationId) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "expected application_id 0x%08X (armtrack), got 0x%08llX",
                  static_cast<unsigned>(kApplicationId), static_cast<unsigned long long>(app));
    throw StoreError(refusal(path_, std::string(buf) + " - another program's database"));
  }
  if (version > kSchemaVersion || version < 1)
    throw StoreError(refusal(path_, "expected schema version 1.." + std::to_string(kSchemaVersion) +
                                        ", got " + std::to_string(version) +
                                        " (written by another armtrack version)"));
  if (options.check == IntegrityCheck::kNone) return;
  std::string report;
  try {
    Statement s(
        db_, options.check == IntegrityCheck::kFull ? "PRAGMA integrity_check(5)" : "PRAGMA quick_check(5)");
    while (s.step()) report += (report.empty() ? "" : "; ") + s.text(0);
  } catch (const StoreError& e) {
    report = e.what();
  }
  if (report != "ok") throw DamagedStoreError(damaged(path_, report));
}

void Database::prepare_schema(const OpenOptions& options) {
  // WAL: readers (sessions list, playback) never block the recorder; commits append to the -wal.
  {
    Statement s(db_, "PRAGMA journal_mode=WAL");
    if (!s.step() || s.text(0) != "wal")
      throw StoreError(path_.string() + ": could not switch to WAL journaling (got '" + s.text(0) +
                       "'); is the folder writable?");
  }
  detail::exec(db_, options.synchronous_full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
  // The page cache's bound (OpenOptions::cache_mib; negative cache_size is KiB). Checkpoints (the
  // only fsyncs with synchronous=NORMAL) come every ~16 MiB of WAL, not every 4 MiB.
  if (options.cache_mib <= 0)
    throw StoreError(path_.string() + ": expected a page cache of at least 1 MiB, got " +
                     std::to_string(options.cache_mib) + " MiB");
  detail::exec(
      db_,
      ("PRAGMA cache_size=-" + std::to_string(static_cast<long long>(options.cache_mib) * 1024)).c_str());
  detail::exec(db_, "PRAGMA wal_autocheckpoint=4000");
  if (detail::query_int(db_, "PRAGMA application_id") == kApplicationId) {
    migrate(detail::query_int(db_, "PRAGMA user_version"));
    return;
  }
  detail::Transaction tx(db_);
  detail::exec(db_, detail::kSchemaSql);
  detail::exec(db_, detail::kLinkSchemaSql);
  detail::exec(db_, ("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str());
  detail::exec(db_, ("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  tx.commit();
}

namespace {
// One function per schema step, each self-contained (the lead renumbers steps at merges).
void migrate_1_to_2(sqlite3* db) { detail::exec(db, detail::kMigrate1To2Sql); }
// 3 adds the session status 'incomplete' (samples lost while recording). Only the sessions table's
// CHECK constraint changes, and only gets wider: SQLite's documented procedure for that edits the
// stored CREATE TABLE text (sqlite.org/lang_altertable.html, "otheralter"), no table copy.
void migrate_2_to_3(sqlite3* db) {
  const std::int64_t schema = detail::query_int(db, "PRAGMA schema_version");
  detail::exec(db, "PRAGMA writable_schema=ON");
  detail::exec(db, R"sql(UPDATE sqlite_master SET sql = replace(sql,
      'CHECK (status IN (''open'', ''complete'', ''interrupted''))',
      'CHECK (status IN (''open'', ''complete'', ''interrupted'', ''incomplete''))')
    WHERE type = 'table' AND name = 'sessions')sql");
  detail::exec(db, ("PRAGMA schema_version=" + std::to_string(schema + 1)).c_str());
  detail::exec(db, "PRAGMA writable_schema=OFF");
  Statement s(db, "PRAGMA integrity_check");
  const std::string check = s.step() ? s.text(0) : "no answer";
  if (check != "ok")
    throw StoreError(detail::db_file(db) + ": migration to schema 3 left it inconsistent: " + check);
}
// Schema 3 -> 4: the link's bookkeeping tables (store/replication.hpp); no row is touched.
void migrate_3_to_4(sqlite3* db) { detail::exec(db, detail::kLinkSchemaSql); }
}  // namespace

// Brings an older armtrack file up to kSchemaVersion, each step in its own transaction with its
// version number, so that a failure leaves the file at the last complete step.
void Database::migrate(std::int64_t from_version) {
  using Step = void (*)(sqlite3*);
  static constexpr Step kSteps[] = {nullptr, migrate_1_to_2, migrate_2_to_3,
                                    migrate_3_to_4};  // kSteps[v] goes from v to v + 1
  static_assert(std::size(kSteps) == kSchemaVersion, "one migration step per schema version");
  for (std::int64_t v = from_version; v < kSchemaVersion; ++v) {
    detail::Transaction tx(db_);
    kSteps[v](db_);
    detail::exec(db_, ("PRAGMA user_version=" + std::to_string(v + 1)).c_str());
    tx.commit();
  }
}

// A session still 'open' with no recorder alive was cut off by a crash (kill -9, power loss): its
// end is the last measurement time that reached the disk.
void Database::recover_open_sessions() {
  try {
    detail::Transaction tx(db_);
    Statement upd(db_, R"sql(
      UPDATE sessions SET status = 'interrupted', t_last_sample_ns = max(t_last_sample_ns,
        coalesce((SELECT max(t_meas_ns) FROM imu_samples WHERE session = sessions.id), 0),
        coalesce((SELECT max(t_exposure_ns) FROM detections WHERE session = sessions.id), 0),
        coalesce((SELECT max(a.t_meas_ns) FROM arm_states a JOIN arm_tracks k ON a.track = k.id
                  WHERE k.session = sessions.id), 0))
      WHERE status = 'open')sql");
    upd.run();
    recovered_ = sqlite3_changes(db_);
    detail::exec(db_,
                 "UPDATE sessions SET t_end_ns = max(t_start_ns, t_last_sample_ns) "
                 "WHERE status = 'interrupted' AND t_end_ns = 0");
    tx.commit();
  } catch (const StoreError&) {
    recovered_ = 0;  // a read-only location: leave them as they are, reading still works
  }
}

std::optional<RecorderLock> RecorderLock::try_acquire(const fs::path& db_file) {
  const auto lock = db_file.string() + ".lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw StoreError("cannot create the lock file " + lock + ": " + std::strerror(errno) +
                     "; check that the folder is writable");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return std::nullopt;
  }
  return RecorderLock(fd);
}

bool RecorderLock::held_by_other(const fs::path& db_file) {
  const auto lock = db_file.string() + ".lock";
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  ::close(fd);
  return held;
}

RecorderLock::~RecorderLock() {
  if (fd_ >= 0) ::close(fd_);
}

RecorderLock::RecorderLock(RecorderLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }

RecorderLock& RecorderLock::operator=(RecorderLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

}  // namespace armtrack::store
