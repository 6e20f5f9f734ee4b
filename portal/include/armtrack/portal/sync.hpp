#pragma once
// Fills the hospital's index from the recorder's store: every session (playbacks excepted), its
// patient, and once the session has ended its figures (range of motion, SPARC/LDLJ, data quality),
// computed as `armtrack sessions report` does: from a smoothed re-fusion of the session, made and
// stored as the track "smoothed" on first use, else from the newest track. The session data stay
// in the store; the index only points at them (store key) and holds the figures.
#include <armtrack/portal/index.hpp>
#include <armtrack/portal/store_access.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace armtrack::portal {

struct SyncOptions {
  bool smooth = true;                ///< make the smoothed re-fusion of finished sessions (writes the store)
  std::chrono::seconds interval{5};  ///< between two passes of the background sync
};

struct SyncResult {
  int added = 0;    ///< sessions new to the index
  int updated = 0;  ///< sessions whose row changed (more samples, ended, figures computed)
  int unchanged = 0;
  std::vector<std::string> problems;  ///< plain words, one per session that could not be done fully
};

/// One pass: new and changed sessions first without figures (quickly visible), then the figures of
/// every ended session that has none yet.
SyncResult sync_index(Index& index, StoreAccess& store, const SyncOptions& options, std::int64_t now_ns);

/// Runs sync_index every interval on its own thread until destroyed.
class Syncer {
 public:
  Syncer(Index& index, StoreAccess& store, SyncOptions options);
  ~Syncer();
  /// Runs a pass now and waits for it (tests, and the first pass at start-up).
  SyncResult run_now();

 private:
  void loop();
  Index& index_;
  StoreAccess& store_;
  SyncOptions options_;
  std::mutex m_, pass_m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace armtrack::portal
