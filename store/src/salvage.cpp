// Reading what is still readable out of a damaged store (a page overwritten, a torn write): the
// sample tables are walked by rowid in windows straight through the table's b-tree (NOT INDEXED:
// a damaged index must not hide good rows); a window that hits a damaged page is split in halves
// down to single rows, so only the rows on damaged pages are lost.
#include <armtrack/store/export.hpp>

#include <algorithm>
#include <functional>

#include "rows.hpp"
#include "sqlite_util.hpp"

namespace armtrack::store {
namespace {

using detail::Statement;

// Upper bound of the rowids to walk: max(rowid) when the table's right edge can be read, else a
// bound from the file size (a row takes more than 8 bytes).
std::int64_t rowid_bound(const Database& db, const std::string& table) {
  try {
    Statement s(db.handle(), ("SELECT max(rowid) FROM " + table).c_str());
    if (s.step() && !s.is_null(0)) return s.i64(0);
    return 0;
  } catch (const StoreError&) {
    return static_cast<std::int64_t>(std::filesystem::file_size(db.path()) / 8);
  }
}

// Reads rows [lo, hi] of `table` whose `owner` column equals `key`; damaged rows are counted into
// `lost`. `read` takes one row of `SELECT *`.
template <class Row>
void walk(const Database& db, const std::string& table, const char* owner, std::int64_t key, std::int64_t lo,
          std::int64_t hi, std::vector<Row>& out, std::size_t& lost, Row (*read)(const Statement&, int)) {
  std::vector<Row> got;
  try {
    Statement s(db.handle(),
                ("SELECT * FROM " + table + " NOT INDEXED WHERE rowid BETWEEN ? AND ? AND " + owner + " = ?")
                    .c_str());
    s.bind(1, lo).bind(2, hi).bind(3, key);
    while (s.step()) got.push_back(read(s, 1));
  } catch (const StoreError&) {
    if (lo == hi) {
      ++lost;  // a row on a damaged page (or a rowid that never existed there: counted once)
      return;
    }
    const std::int64_t mid = lo + (hi - lo) / 2;
    walk(db, table, owner, key, lo, mid, out, lost, read);
    walk(db, table, owner, key, mid + 1, hi, out, lost, read);
    return;
  }
  out.insert(out.end(), got.begin(), got.end());
}

template <class Row>
std::vector<Row> salvage_table(const Database& db, const std::string& table, const char* owner,
                               std::int64_t key, std::size_t& lost, Row (*read)(const Statement&, int)) {
  std::vector<Row> out;
  const std::int64_t bound = rowid_bound(db, table);
  constexpr std::int64_t kWindow = 4096;
  for (std::int64_t lo = 1; lo <= bound; lo += kWindow)
    walk(db, table, owner, key, lo, lo + kWindow - 1, out, lost, read);
  return out;
}

}  // namespace

SessionData salvage_session(const Database& db, SessionKey key, const std::string& track,
                            SalvageReport* report) {
  SalvageReport r;
  SessionData d;
  auto s = db.session(key);  // the sessions table is small: damaged there, nothing can be placed
  if (!s) throw StoreError(db.path().string() + ": no session " + std::to_string(key));
  d.session = *s;
  d.imu = salvage_table<ImuRecord>(db, "imu_samples", "session", key, r.unreadable_imu, detail::read_imu);
  d.detections = salvage_table<DetectionRecord>(db, "detections", "session", key, r.unreadable_detections,
                                                detail::read_detection);
  std::optional<TrackRow> t;
  try {
    t = db.track(key, track);
  } catch (const StoreError&) {
    r.tracks_unreadable = true;
  }
  if (t) {
    d.track = t->name;
    d.states = salvage_table<ArmStateRecord>(db, "arm_states", "track", t->id, r.unreadable_states,
                                             detail::read_arm_state);
  }
  auto by_time = [](const auto& a, const auto& b) { return a.t_meas_ns < b.t_meas_ns; };
  std::stable_sort(d.imu.begin(), d.imu.end(), by_time);
  std::stable_sort(d.states.begin(), d.states.end(), by_time);
  std::stable_sort(d.detections.begin(), d.detections.end(),
                   [](const auto& a, const auto& b) { return a.t_exposure_ns < b.t_exposure_ns; });
  d.t0_ns = s->meta.t_start_ns;
  if (report) *report = r;
  return d;
}

}  // namespace armtrack::store
