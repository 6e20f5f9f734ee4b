#include <sys/statvfs.h>
#include <unistd.h>
#include <armtrack/store/session_writer.hpp>

#include <cstdio>
#include <set>

#include "rows.hpp"
#include "schema.hpp"

namespace armtrack::store {
using Clock = std::chrono::steady_clock;

namespace {

Database open_locked(const std::filesystem::path& file, const WriterOptions& options,
                     std::optional<RecorderLock>& lock) {
  // The lock file sits beside the database: its folder must exist first.
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (ec)
    throw StoreError("cannot create the folder " + file.parent_path().string() +
                     " for the store: " + ec.message());
  lock = RecorderLock::try_acquire(file);
  if (!lock)
    throw StoreError("another recorder is writing into " + file.string() + " (it holds " + file.string() +
                     ".lock); stop it or use --db with another file");
  OpenOptions open = options.open;
  open.caller_holds_recorder_lock = true;
  open.read_only = false;
  return Database(file, open);
}

// What the filesystem says about a failed write, in plain words ("" when it says nothing): SQLite
// reports only "disk I/O error" for a read-only remount, for instance.
std::string diagnose(const std::filesystem::path& file) {
  struct statvfs st {};
  if (::statvfs(file.parent_path().empty() ? "." : file.parent_path().c_str(), &st) != 0) return "";
  if (st.f_flag & ST_RDONLY) return "; its filesystem is mounted read-only";
  if (static_cast<unsigned long long>(st.f_bavail) * st.f_frsize < 64 * 1024) return "; its disk is full";
  if (::access(file.c_str(), W_OK) != 0) return "; the file is not writable";
  return "";
}

double ms_since(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

}  // namespace

SessionWriter::SessionWriter(const std::filesystem::path& file, const WriterOptions& options)
    : path_(file), options_(options), db_(open_locked(file, options, lock_)) {
  recovered_ = db_.recovered_sessions();
  next_key_ = detail::query_int(db_.handle(), "SELECT coalesce(max(id), 0) FROM sessions") + 1;
  next_track_ = detail::query_int(db_.handle(), "SELECT coalesce(max(id), 0) FROM arm_tracks") + 1;
  pending_.reserve(4096);
  // Commits only append to the WAL; a second connection copies it into the database file.
  detail::exec(db_.handle(), "PRAGMA wal_autocheckpoint=0");
  thread_ = std::thread([this] { run(); });
  checkpointer_ = std::thread([this] { run_checkpoints(); });
}

SessionWriter::~SessionWriter() {
  {
    std::lock_guard lk(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  stop_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (checkpointer_.joinable()) checkpointer_.join();
  try {
    std::vector<SessionKey> still_open;
    for (const auto& [key, live] : sessions_)
      if (live.open) still_open.push_back(key);
    for (SessionKey key : still_open) {
      detail::Statement s(db_.handle(),
                          "UPDATE sessions SET status = 'interrupted', "
                          "t_end_ns = max(t_start_ns, t_last_sample_ns) WHERE id = ? AND status = 'open'");
      s.bind(1, key);
      s.run();
    }
  } catch (...) {
    // The next open recovers them instead.
  }
}

SessionKey SessionWriter::open_session(const SessionMeta& meta) {
  std::unique_lock lk(mutex_);
  const auto name = std::make_pair(meta.patient_id, meta.session_id);
  SessionKey key = 0;
  std::int64_t track = 0, lagged = 0;
  if (auto it = by_name_.find(name); it != by_name_.end()) {
    key = it->second;
    if (sessions_[key].open) return key;  // SessionInfo repeated (durable, re-delivered)
    track = sessions_[key].track;
    lagged = sessions_[key].lagged_track;
  } else {
    // A session recorded before this writer started (recorder restarted mid-session) keeps its key.
    // Only the writer thread writes, under the recorder lock, so reading here is safe.
    detail::Statement s(db_.handle(),
                        "SELECT s.id, (SELECT min(k.id) FROM arm_tracks k WHERE k.session = s.id "
                        "AND k.name = 'live'), (SELECT min(k.id) FROM arm_tracks k WHERE k.session = s.id "
                        "AND k.name = 'lagged') FROM sessions s WHERE patient_id = ? AND session_id = ?");
    s.bind(1, meta.patient_id).bind(2, meta.session_id);
    if (s.step()) {
      key = s.i64(0);
      track = s.is_null(1) ? 0 : s.i64(1);
      lagged = s.is_null(2) ? 0 : s.i64(2);
    } else {
      key = next_key_++;
    }
    by_name_[name] = key;
  }
  if (track == 0) track = next_track_++;
  if (lagged == 0) lagged = next_track_++;
  sessions_[key] = Live{track, lagged, true};
  if (pending_.empty()) first_pending_ = Clock::now();
  pending_.push_back(Item{key, OpenEvent{meta, track}});
  ++items_pushed_;
  wake_.notify_one();
  return key;
}

std::optional<SessionKey> SessionWriter::find_open(const std::string& patient_id,
                                                   const std::string& session_id) const {
  std::lock_guard lk(mutex_);
  auto it = by_name_.find({patient_id, session_id});
  if (it == by_name_.end()) return std::nullopt;
  auto s = sessions_.find(it->second);
  if (s == sessions_.end() || !s->second.open) return std::nullopt;
  return it->second;
}

void SessionWriter::close_session(SessionKey key, std::int64_t t_end_ns) {
  std::lock_guard lk(mutex_);
  auto it = sessions_.find(key);
  if (it == sessions_.end() || !it->second.open) return;
  it->second.open = false;
  if (pending_.empty()) first_pending_ = Clock::now();
  pending_.push_back(Item{key, CloseEvent{t_end_ns}});
  ++items_pushed_;
  wake_.notify_one();
}

template <class R>
bool SessionWriter::push(SessionKey key, R&& r) {
  std::unique_lock lk(mutex_);
  auto it = sessions_.find(key);
  if (it == sessions_.end() || !it->second.open) {
    ++stats_.dropped;
    return false;
  }
  if (pending_samples_ >= options_.queue_capacity) {
    // kBlock waits for room, but not on a store that cannot be written (it may stay so).
    if (options_.overflow == OverflowPolicy::kBlock)
      space_.wait(lk, [&] { return pending_samples_ < options_.queue_capacity || !error_.empty(); });
    if (pending_samples_ >= options_.queue_capacity) {
      ++stats_.dropped;
      it->second.lost = true;
      return false;
    }
  }
  const bool was_empty = pending_.empty();
  if (was_empty) first_pending_ = Clock::now();
  pending_.push_back(Item{key, Payload(std::forward<R>(r))});
  ++pending_samples_;
  ++items_pushed_;
  ++stats_.enqueued;
  stats_.queue_high_water = std::max(stats_.queue_high_water, pending_samples_);
  if (was_empty) wake_.notify_one();  // the writer sleeps untimed while nothing is queued
  return true;
}

bool SessionWriter::append(SessionKey key, const ImuRecord& r) { return push(key, r); }
bool SessionWriter::append(SessionKey key, const DetectionRecord& r) { return push(key, r); }
bool SessionWriter::append(SessionKey key, const ArmStateRecord& r) { return push(key, r); }
bool SessionWriter::append_lagged(SessionKey key, const ArmStateRecord& r, double lag_s) {
  return push(key, LaggedState{r, lag_s});
}
bool SessionWriter::append(SessionKey key, const HealthRecord& r) { return push(key, r); }

void SessionWriter::flush() {
  std::unique_lock lk(mutex_);
  const std::uint64_t target = items_pushed_;
  flush_requested_ = true;
  wake_.notify_all();
  space_.wait(lk, [&] { return items_done_ >= target || !error_.empty(); });
}

WriterStats SessionWriter::stats() const {
  std::lock_guard lk(mutex_);
  return stats_;
}

std::string SessionWriter::error() const {
  std::lock_guard lk(mutex_);
  return error_;
}

void SessionWriter::run_checkpoints() {
  std::optional<Database> db;
  try {
    OpenOptions o = options_.open;
    o.check = IntegrityCheck::kNone;
    o.caller_holds_recorder_lock = false;  // our lock is held: this open recovers nothing
    db.emplace(path_, o);
  } catch (const std::exception&) {
    return;  // the writer connection still works; the WAL is copied at close
  }
  std::unique_lock lk(mutex_);
  while (!stop_) {
    stop_cv_.wait_for(lk, options_.checkpoint_interval, [&] { return stop_; });
    if (stop_) break;
    lk.unlock();
    try {
      db->exec("PRAGMA wal_checkpoint(PASSIVE)");
    } catch (const std::exception&) {
      // A full disk shows up in the writer's commits; nothing to add here.
    }
    lk.lock();
  }
}

void SessionWriter::run() {
  std::vector<Item> batch;
  batch.reserve(4096);
  std::unique_lock lk(mutex_);
  while (true) {
    // Sleep until the oldest queued item has waited one commit interval, or stop / flush.
    if (pending_.empty()) {
      wake_.wait(lk, [&] { return stop_ || flush_requested_ || !pending_.empty(); });
    }
    if (!pending_.empty() && !stop_ && !flush_requested_)
      wake_.wait_until(lk, first_pending_ + options_.commit_interval,
                       [&] { return stop_ || flush_requested_; });
    flush_requested_ = false;
    if (pending_.empty()) {
      space_.notify_all();
      if (stop_) return;
      continue;
    }
    batch.swap(pending_);
    const auto t_oldest = first_pending_;
    const std::size_t samples = pending_samples_;
    pending_samples_ = 0;
    tracks_.clear();
    lagged_tracks_.clear();
    lost_.clear();
    for (const auto& [key, live] : sessions_)
      tracks_[key] = live.track, lagged_tracks_[key] = live.lagged_track, lost_[key] = live.lost;
    space_.notify_all();
    lk.unlock();

    const auto t0 = Clock::now();
    std::string failure;
    try {
      write_batch(batch);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    const auto t1 = Clock::now();

    lk.lock();
    if (!failure.empty()) {
      retry_later(batch, samples, t_oldest, failure, lk);
      if (stop_ && pending_.empty()) return;
      continue;
    }
    items_done_ += batch.size();
    if (!error_.empty()) {
      std::fprintf(stderr, "store: %s can be written again: recording goes on\n", path_.c_str());
      error_.clear();
    }
    {
      stats_.committed += samples;
      ++stats_.commits;
      const double d = ms_since(t0, t1);
      total_commit_ms_ += d;
      stats_.max_commit_duration_ms = std::max(stats_.max_commit_duration_ms, d);
      stats_.mean_commit_duration_ms = total_commit_ms_ / static_cast<double>(stats_.commits);
      stats_.max_commit_latency_ms = std::max(stats_.max_commit_latency_ms, ms_since(t_oldest, t1));
    }
    batch.clear();
    space_.notify_all();
    if (stop_ && pending_.empty()) return;
  }
}

// A failed batch goes back to the front of the queue (its order kept) and is tried again after
// retry_interval, unless the writer is stopping: then it is lost, counted, and its sessions marked.
void SessionWriter::retry_later(std::vector<Item>& batch, std::size_t samples, Clock::time_point t_oldest,
                                const std::string& failure, std::unique_lock<std::mutex>& lk) {
  ++stats_.failed_commits;
  const bool first = error_.empty();
  error_ = "cannot write the sessions into " + path_.string() + " (" + failure + diagnose(path_) +
           "). Samples wait in memory (" + std::to_string(options_.queue_capacity) +
           " at most) and are written when it works again; beyond that they are dropped and the session is "
           "marked incomplete";
  if (first) std::fprintf(stderr, "store: %s\n", error_.c_str());
  if (stop_) {
    items_done_ += batch.size();
    stats_.lost_in_failed_commits += samples;
    for (const auto& item : batch)
      if (auto it = sessions_.find(item.key); it != sessions_.end()) it->second.lost = true;
    batch.clear();
    space_.notify_all();
    return;
  }
  pending_.insert(pending_.begin(), std::make_move_iterator(batch.begin()),
                  std::make_move_iterator(batch.end()));
  pending_samples_ += samples;
  first_pending_ = t_oldest;
  batch.clear();
  space_.notify_all();  // flush() and kBlock producers see the error
  wake_.wait_for(lk, options_.retry_interval, [&] { return stop_; });
}

// One transaction for the whole batch: every sample of it is on disk, or none (SQLite's atomic
// commit), so a failure leaves the database as it was after the previous batch.
void SessionWriter::write_batch(std::vector<Item>& batch) {
  sqlite3* db = db_.handle();
  detail::Transaction tx(db);
  detail::Statement imu(db, detail::kInsertImu), det(db, detail::kInsertDetection),
      arm(db, detail::kInsertArmState), health(db, detail::kInsertHealth);
  std::map<SessionKey, std::int64_t> latest;  // newest measurement time per session
  std::set<SessionKey> lag_written;           // sessions whose lagged track's settings this batch wrote
  auto touch = [&](SessionKey k, std::int64_t t) {
    auto [it, fresh] = latest.emplace(k, t);
    if (!fresh && t > it->second) it->second = t;
  };
  for (auto& item : batch) {
    const SessionKey key = item.key;
    if (auto* r = std::get_if<ImuRecord>(&item.payload)) {
      detail::insert(imu, key, *r);
      touch(key, r->t_meas_ns);
    } else if (auto* d = std::get_if<DetectionRecord>(&item.payload)) {
      detail::insert(det, key, *d);
      touch(key, d->t_exposure_ns);
    } else if (auto* a = std::get_if<ArmStateRecord>(&item.payload)) {
      detail::insert(arm, tracks_[key], *a);
      touch(key, a->t_meas_ns);
    } else if (auto* l = std::get_if<LaggedState>(&item.payload)) {
      if (lag_written.insert(key).second) {  // once per batch: a failed batch is written again whole
        // The track's row with its first state (its id reserved with the live one's), so that a
        // session without a lagged track (the deterministic method) has none in the store.
        detail::Statement lt(db,
                             "INSERT OR IGNORE INTO arm_tracks (id, session, name, method, "
                             "settings, created_ns) VALUES (?, ?, 'lagged', 'lagged', '', ?)");
        lt.bind(1, lagged_tracks_[key]).bind(2, key).bind(3, l->record.t_meas_ns);
        lt.run();
        char settings[32];
        std::snprintf(settings, sizeof settings, "lag_s=%.3f", l->lag_s);
        detail::Statement u(db, "UPDATE arm_tracks SET settings = ? WHERE id = ?");
        u.bind(1, std::string(settings)).bind(2, lagged_tracks_[key]);
        u.run();
      }
      detail::insert(arm, lagged_tracks_[key], l->record);
      touch(key, l->record.t_meas_ns);
    } else if (auto* h = std::get_if<HealthRecord>(&item.payload)) {
      detail::insert(health, key, *h);
    } else if (auto* o = std::get_if<OpenEvent>(&item.payload)) {
      detail::upsert_session(db, key, o->meta);
      detail::Statement t(db,
                          "INSERT OR IGNORE INTO arm_tracks (id, session, name, method, "
                          "settings, created_ns) VALUES (?, ?, 'live', 'live', '', ?)");
      t.bind(1, o->track).bind(2, key).bind(3, o->meta.t_start_ns);
      t.run();
    } else if (auto* c = std::get_if<CloseEvent>(&item.payload)) {
      if (auto it = latest.find(key); it != latest.end()) {
        detail::Statement u(db,
                            "UPDATE sessions SET t_last_sample_ns = max(t_last_sample_ns, ?) "
                            "WHERE id = ?");
        u.bind(1, it->second).bind(2, key);
        u.run();
      }
      detail::close_session(db, key, c->t_end_ns, lost_[key]);
    }
  }
  detail::Statement u(db, "UPDATE sessions SET t_last_sample_ns = max(t_last_sample_ns, ?) WHERE id = ?");
  for (const auto& [key, t] : latest) {
    u.bind(1, t).bind(2, key);
    u.run();
  }
  tx.commit();
}

}  // namespace armtrack::store
