#pragma once
// The session store: one SQLite file (WAL) holding sessions, the samples of every armtrack topic with
// their measurement and receipt times, and arm-state tracks (the live fusion output plus re-fusions).
//
// Opening never overwrites: a file that is not an armtrack store (other SQLite application_id, a newer
// schema, not SQLite at all, or failing SQLite's integrity check) is refused with StoreError naming the
// file and what was found. Sessions left open by a recorder that died are marked interrupted on open,
// unless a live recorder holds the store's lock file (FILE.lock).
#include <armtrack/store/records.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;

namespace armtrack::store {

/// Any failure of the store: what().
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The file is an armtrack store but damaged (SQLite's integrity check fails, or a page cannot be
/// read): what() says so in plain words. Open it with OpenOptions::watcher() to read what is left.
class DamagedStoreError : public StoreError {
 public:
  using StoreError::StoreError;
};

/// SQLite application_id of an armtrack store ('ARMT').
constexpr std::int32_t kApplicationId = 0x41524D54;
/// Schema version (PRAGMA user_version) this build writes and reads. An older file opened for
/// writing is migrated to it step by step (database.cpp); opened read-only it is read as it is.
/// 2: arm_states has the elbow covariance (ce0..ce8). 3: a session's status may be 'incomplete'.
/// 4: the home-to-hospital link's bookkeeping (link_inbound, link_sessions, link_outbound).
constexpr std::int32_t kSchemaVersion = 4;

/// The per-user default database: $XDG_DATA_HOME/armtrack/sessions.db, else
/// ~/.local/share/armtrack/sessions.db. Does not create anything.
std::filesystem::path default_db_path();

enum class IntegrityCheck { kNone, kQuick, kFull };

struct OpenOptions {
  bool create = true;                             ///< create the file (and its folder) when missing
  bool read_only = false;                         ///< open without writing (no recovery, no schema)
  IntegrityCheck check = IntegrityCheck::kQuick;  ///< SQLite check run on an existing file
  bool synchronous_full = false;                  ///< fsync every commit (power-loss safe) vs. WAL NORMAL
  int busy_timeout_ms = 5000;                     ///< wait this long for another connection's lock
  bool caller_holds_recorder_lock = false;        ///< recover open sessions even though FILE.lock is held
  bool recover_open_sessions = true;  ///< mark sessions left open as interrupted (false: another store
                                      ///< owns their state, as a home owns the hospital's copy)
  /// Bound of SQLite's page cache (PRAGMA cache_size), MiB: it fills up to this as the store grows
  /// and is held for as long as the connection is open. One patient's recorder appends to a few
  /// index leaves and needs little; a store many patients' sessions interleave in (a hospital
  /// recorder of every partition) keeps each session's leaves hot in a larger one.
  int cache_mib = kHomeCacheMib;
  static constexpr int kHomeCacheMib = 8;
  static constexpr int kManyPatientsCacheMib = 64;

  /// Looking at a store a recorder may be writing right now: the file must exist, nothing is
  /// written, no integrity check (it would read the whole file on every look).
  static OpenOptions watcher() {
    OpenOptions o;
    o.create = false;
    o.read_only = true;
    o.check = IntegrityCheck::kNone;
    return o;
  }
};

/// What `info ID` prints for one topic of a session.
struct TopicStats {
  std::string topic;  ///< "ImuSample", "Detection", "ArmState:<track>", "NodeHealth"
  std::int64_t count = 0;
  std::int64_t t_first_ns = 0;
  std::int64_t t_last_ns = 0;
  double rate_hz = 0.0;    ///< (count - 1) / span
  double max_gap_s = 0.0;  ///< longest interval between consecutive measurement times
  std::int64_t gaps = 0;   ///< intervals longer than 3 nominal periods (median interval)
};

/// One connection to a store file. Not thread-safe: one Database per thread.
class Database {
 public:
  /// Opens (creating when allowed) the store at `file`. Throws StoreError.
  explicit Database(const std::filesystem::path& file, const OpenOptions& options = {});
  ~Database();
  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::filesystem::path& path() const { return path_; }
  sqlite3* handle() const { return db_; }
  /// Sessions this open marked interrupted (left open by a recorder that died).
  int recovered_sessions() const { return recovered_; }

  std::vector<SessionRow> list_sessions() const;
  /// By row key ("12") or by session_id ("20261212T101500Z-ab12"); nullopt when absent.
  std::optional<SessionRow> find_session(const std::string& id_or_key) const;
  std::optional<SessionRow> session(SessionKey key) const;

  std::vector<ImuRecord> imu(SessionKey key, std::int64_t from_ns = INT64_MIN,
                             std::int64_t to_ns = INT64_MAX) const;
  std::vector<DetectionRecord> detections(SessionKey key, std::int64_t from_ns = INT64_MIN,
                                          std::int64_t to_ns = INT64_MAX) const;
  std::vector<HealthRecord> health(SessionKey key) const;
  std::vector<TrackRow> tracks(SessionKey key) const;
  /// The track of that name, or when `name` is empty the newest one other than "lagged" (a re-fusion,
  /// else "live"); nullopt when none.
  std::optional<TrackRow> track(SessionKey key, const std::string& name = "live") const;
  std::vector<ArmStateRecord> arm_states(std::int64_t track_id, std::int64_t from_ns = INT64_MIN,
                                         std::int64_t to_ns = INT64_MAX) const;
  std::vector<TopicStats> topic_stats(SessionKey key) const;

  /// Stores a new arm-state track (e.g. a re-fusion) in one transaction; returns its id.
  std::int64_t add_track(SessionKey key, const std::string& name, const std::string& method,
                         const std::string& settings, const std::vector<ArmStateRecord>& rows);
  /// Deletes a session and everything it holds; false when it did not exist.
  bool delete_session(SessionKey key);

  /// Runs `sql` (no results). Throws StoreError with the path and SQLite's message.
  void exec(const std::string& sql);

 private:
  void check_existing(const OpenOptions& options);
  void prepare_schema(const OpenOptions& options);
  void migrate(std::int64_t from_version);
  void recover_open_sessions();

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  int recovered_ = 0;
};

/// Holds FILE.lock (flock) while a recorder writes into FILE; nullopt when another process holds it.
class RecorderLock {
 public:
  static std::optional<RecorderLock> try_acquire(const std::filesystem::path& db_file);
  /// True when some process holds the recorder lock of `db_file` right now.
  static bool held_by_other(const std::filesystem::path& db_file);
  ~RecorderLock();
  RecorderLock(RecorderLock&& other) noexcept;
  RecorderLock& operator=(RecorderLock&& other) noexcept;
  RecorderLock(const RecorderLock&) = delete;
  RecorderLock& operator=(const RecorderLock&) = delete;

 private:
  explicit RecorderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace armtrack::store
