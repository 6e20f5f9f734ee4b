#pragma once
// The recorder's side of the store: samples go into a bounded in-memory queue and a writer thread
// commits everything queued once per commit interval in one transaction (WAL). A crash loses at most
// what was queued since the last commit (<= commit_interval + one commit's duration).
//
// Bounded memory: at most `queue_capacity` samples wait in memory. When the queue is full, the
// policy decides: kDropNewest refuses the sample (append() returns false, stats().dropped counts it;
// the DDS callback is never blocked), kBlock makes append() wait for the writer (for offline imports
// and benchmarks). Session open/close events are never dropped.
//
// A failed commit (full disk, read-only file, I/O error) rolls back that batch and leaves the
// database as it was: error() says what happened in plain words, the batch goes back to the front of
// the queue and is tried again every retry_interval. Samples keep queueing meanwhile; once the queue
// is full they are dropped (counted), and a session that lost any sample is closed 'incomplete'
// instead of 'complete'. When a commit works again, error() is empty and recording goes on.
#include <armtrack/store/database.hpp>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>
#include <variant>

namespace armtrack::store {

enum class OverflowPolicy { kDropNewest, kBlock };

struct WriterOptions {
  std::chrono::milliseconds commit_interval{100};         ///< longest wait of a sample before its commit
  std::size_t queue_capacity = 200000;                    ///< samples held in memory at most (~60 MB)
  OverflowPolicy overflow = OverflowPolicy::kDropNewest;  ///< what a full queue does
  OpenOptions open;                                       ///< how the file is opened
  std::chrono::milliseconds checkpoint_interval{1000};    ///< WAL -> database file copy, off the commit path
  std::chrono::milliseconds retry_interval{500};          ///< after a failed commit, wait this long to retry
};

struct WriterStats {
  std::uint64_t enqueued = 0;                ///< samples accepted into the queue
  std::uint64_t committed = 0;               ///< samples on disk
  std::uint64_t dropped = 0;                 ///< refused: queue full, or unknown / closed session
  std::uint64_t lost_in_failed_commits = 0;  ///< accepted, then still unwritable when the writer stopped
  std::uint64_t failed_commits = 0;          ///< commits that failed (and were retried)
  std::uint64_t commits = 0;
  std::size_t queue_high_water = 0;     ///< most samples ever waiting
  double max_commit_latency_ms = 0.0;   ///< oldest sample's enqueue -> its commit done
  double max_commit_duration_ms = 0.0;  ///< BEGIN -> COMMIT of one batch
  double mean_commit_duration_ms = 0.0;
};

class SessionWriter {
 public:
  /// Takes the store's recorder lock (StoreError when another recorder writes into it), opens or
  /// creates the file, marks sessions a crashed recorder left open as interrupted.
  explicit SessionWriter(const std::filesystem::path& file, const WriterOptions& options = {});
  /// Commits what is queued; sessions still open are marked interrupted (the recording stopped
  /// before the session ended). Never throws.
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  /// Opens (or re-opens after a recorder restart) the session; returns its key at once.
  SessionKey open_session(const SessionMeta& meta);
  /// Key of an open session of this writer; nullopt when unknown.
  std::optional<SessionKey> find_open(const std::string& patient_id, const std::string& session_id) const;
  /// Ends the session (complete) at t_end_ns; later samples of it are refused.
  void close_session(SessionKey key, std::int64_t t_end_ns);

  bool append(SessionKey key, const ImuRecord& r);
  bool append(SessionKey key, const DetectionRecord& r);
  /// Into the session's "live" track.
  bool append(SessionKey key, const ArmStateRecord& r);
  /// Into the session's "lagged" track (the fixed-lag smoother's, issue #16; made with its first state),
  /// whose settings say its lag ("lag_s=0.500").
  bool append_lagged(SessionKey key, const ArmStateRecord& r, double lag_s);
  bool append(SessionKey key, const HealthRecord& r);

  /// Blocks until everything appended so far is committed (or failed).
  void flush();
  WriterStats stats() const;
  /// Empty while healthy; else what goes wrong right now (file, SQLite message, what happens to the
  /// samples). Clears itself when a retried commit works.
  std::string error() const;
  const std::filesystem::path& path() const { return path_; }
  int recovered_sessions() const { return recovered_; }

 private:
  struct OpenEvent {
    SessionMeta meta;
    std::int64_t track;
  };
  struct CloseEvent {
    std::int64_t t_end_ns;
  };
  struct LaggedState {
    ArmStateRecord record;
    double lag_s;
  };
  using Payload = std::variant<ImuRecord, DetectionRecord, ArmStateRecord, HealthRecord, OpenEvent,
                               CloseEvent, LaggedState>;
  struct Item {
    SessionKey key;
    Payload payload;
  };
  struct Live {
    std::int64_t track = 0;
    std::int64_t lagged_track = 0;
    bool open = true;
    bool lost = false;  // a sample of it was dropped: it closes 'incomplete'
  };

  template <class R>
  bool push(SessionKey key, R&& r);
  void run();
  void run_checkpoints();
  void write_batch(std::vector<Item>& batch);
  void retry_later(std::vector<Item>& batch, std::size_t samples,
                   std::chrono::steady_clock::time_point t_oldest, const std::string& failure,
                   std::unique_lock<std::mutex>& lk);

  std::filesystem::path path_;
  WriterOptions options_;
  std::optional<RecorderLock> lock_;
  Database db_;
  int recovered_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable wake_;   // writer: stop / flush requested
  std::condition_variable space_;  // producers: queue has room / batch done
  std::vector<Item> pending_;
  std::size_t pending_samples_ = 0;
  std::chrono::steady_clock::time_point first_pending_;
  std::map<std::pair<std::string, std::string>, SessionKey> by_name_;
  std::map<SessionKey, Live> sessions_;
  std::map<SessionKey, std::int64_t> tracks_;         // writer thread's copy: session -> live track
  std::map<SessionKey, std::int64_t> lagged_tracks_;  // ... -> lagged track
  std::map<SessionKey, bool> lost_;                   // writer thread's copy: session -> samples lost
  SessionKey next_key_ = 1;
  std::int64_t next_track_ = 1;
  std::uint64_t items_pushed_ = 0, items_done_ = 0;
  bool flush_requested_ = false;
  bool stop_ = false;
  std::string error_;
  WriterStats stats_;
  double total_commit_ms_ = 0.0;
  std::thread thread_;
  std::condition_variable stop_cv_;  // checkpointer: stop requested (never shares wake_)
  std::thread checkpointer_;         // own connection: checkpoints (the fsyncs) never delay a commit
};

}  // namespace armtrack::store
