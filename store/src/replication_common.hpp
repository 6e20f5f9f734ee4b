#pragma once
// Internal: what the two sides of replication share: which table a stream's rows are in, reading rows
// generically, and the checksum of a stream.
#include <armtrack/store/replication.hpp>

#include <sqlite3.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "row_codec.hpp"

namespace armtrack::store::detail {

/// Wall-clock time now, ns since the Unix epoch (the link's bookkeeping stamps).
inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Where a stream's rows live: a table and the column holding the session (or track) key.
struct StreamTable {
  const char* table;
  const char* key_column;
  bool track = false;  ///< an arm-state track: the key is the track id of `track_name`
  std::string track_name;
};
/// nullopt for a stream name that is none of "imu", "detection", "health", "arm:<track>".
std::optional<StreamTable> stream_table(const std::string& stream);
/// The streams every session has ("imu", "detection", "health"), then "arm:<name>" per track.
std::vector<std::string> session_streams(sqlite3* db, SessionKey key);
/// The id of the session's track of that name; nullopt when it has none.
std::optional<std::int64_t> track_id(sqlite3* db, SessionKey key, const std::string& name);

/// Column names of a table, in table order.
std::vector<std::string> table_columns(sqlite3* db, const char* table);

/// Runs `sql` (whose first result column is the rowid, then `SELECT *`'s columns) and collects the
/// rows without the columns named in `skip`.
RowSet select_rows(sqlite3* db, const std::string& sql, const std::vector<Value>& params,
                   const std::vector<std::string>& skip, std::size_t max_bytes = SIZE_MAX);

/// Row count, checksum and last cursor of every row of a stream (reads them all).
StreamDigest digest(sqlite3* db, SessionKey key, const std::string& stream);

}  // namespace armtrack::store::detail
