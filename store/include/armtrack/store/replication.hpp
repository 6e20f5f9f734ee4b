#pragma once
// Copying sessions from one store into another, row by row and unchanged: the store-and-forward of
// the home-to-hospital link (issue #14). The home's store is the source of truth.
//
// Every row of a session belongs to one stream: "imu", "detection", "health" or "arm:<track name>".
// Within a stream a row is known by its home cursor, its rowid in the home's table. Rows are only
// ever appended, so a stream's copy is complete up to a cursor. Rows travel in batches of a stream
// with cursors in (after, last]. The hospital applies a batch in one transaction together with its
// new mark (link_inbound): rows at or below the mark are skipped, so a batch delivered twice is
// stored once, and a hospital that restarts resumes from what is on its disk.
//
// Once a session has ended at the home, its manifest carries every stream's row count and checksum.
// The hospital's copy is complete when its own rows give the same; a stream that does not is emptied
// and sent again.
//
// Rows carry every column of their table as SQLite has them (integers, reals, text; the session or
// track key is the receiving store's own), so the copy is identical whatever columns the schema has.
// Both stores must have the same columns (a version mismatch is refused in plain words).
#include <armtrack/store/database.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace armtrack::store {

/// Row count, checksum and last cursor of a stream. The checksum is order-independent: the sum of
/// per-row 64-bit FNV-1a hashes over every column but the session/track key, by column name.
struct StreamDigest {
  std::string stream;
  std::int64_t rows = 0;
  std::uint64_t checksum = 0;  ///< only when the manifest is final (0 otherwise)
  std::int64_t last = 0;       ///< the stream's last home cursor (0: no rows)
};

/// What a home says about one of its sessions.
struct Manifest {
  std::string patient_id;
  std::string session_id;
  SessionStatus status = SessionStatus::kOpen;  ///< at the home
  std::vector<std::uint8_t> session_row;        ///< its `sessions` row (encoded)
  std::vector<std::uint8_t> track_rows;         ///< its `arm_tracks` rows (encoded)
  std::vector<StreamDigest> streams;            ///< every stream, in a fixed order
  bool final = false;  ///< the session has ended at the home: no row will be added; checksums set
};
std::vector<std::uint8_t> encode(const Manifest& m);
/// Throws StoreError when the bytes are not a manifest.
Manifest decode_manifest(const std::uint8_t* data, std::size_t size);

/// Rows of one stream of one session with home cursors in (after, last], encoded.
struct RowBatch {
  std::int64_t after = 0;
  std::int64_t last = 0;
  std::uint32_t rows = 0;
  std::vector<std::uint8_t> bytes;
};

/// The home's side: reads its store (rows are never written here) and remembers what the hospital
/// confirmed (table link_outbound). Opens its own connection; the recorder may write meanwhile.
class ReplicationSource {
 public:
  explicit ReplicationSource(const std::filesystem::path& file);
  ~ReplicationSource();
  ReplicationSource(const ReplicationSource&) = delete;
  ReplicationSource& operator=(const ReplicationSource&) = delete;

  /// Sessions whose copy the hospital has not confirmed (a session that gained a track since its
  /// confirmation counts again), oldest first.
  std::vector<SessionKey> unconfirmed();
  /// The session's manifest. With `digests` (only for an ended session) every stream's checksum,
  /// which reads all its rows.
  Manifest manifest(SessionKey key, bool digests);
  /// Up to `max_rows` rows of `stream` after cursor `after`, up to cursor `upto`, stopping at about
  /// `max_bytes` encoded. An empty batch when there is nothing in that range.
  RowBatch read(SessionKey key, const std::string& stream, std::int64_t after, std::int64_t upto,
                std::size_t max_rows, std::size_t max_bytes);
  /// The hospital holds an identical copy of the session: it is not offered again.
  void confirm(SessionKey key, const Manifest& m);
  /// Sessions the hospital has confirmed: key -> when.
  std::map<SessionKey, std::int64_t> confirmed();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A stream's progress at the hospital.
struct StreamMark {
  std::string stream;
  std::int64_t cursor = 0;  ///< every home row up to this cursor is stored here
  std::int64_t rows = 0;    ///< rows stored here
};

/// The hospital's side: applies manifests and batches into its store. Holds the store's recorder lock
/// (nothing else may record into it). Not thread-safe: one thread applies everything.
class ReplicationSink {
 public:
  explicit ReplicationSink(const std::filesystem::path& file);
  ~ReplicationSink();
  ReplicationSink(const ReplicationSink&) = delete;
  ReplicationSink& operator=(const ReplicationSink&) = delete;

  enum class Verdict {
    kCatchingUp,  ///< rows are still to come
    kComplete,    ///< final manifest, every stream's rows and checksum identical to the home's
    kMismatch     ///< final manifest, every row has arrived, a checksum differs: `resend` emptied
  };
  struct ManifestResult {
    SessionKey key = 0;
    std::vector<StreamMark> marks;  ///< every stream of the manifest
    Verdict verdict = Verdict::kCatchingUp;
    std::vector<std::string> resend;  ///< streams emptied (kMismatch): the home sends them again
    std::int64_t outstanding = 0;     ///< rows the home has that are not here
    std::string detail;               ///< plain words on a mismatch
  };
  /// Upserts the session and its tracks, keeps the home's totals; a final manifest whose rows have
  /// all arrived is checked (which reads them back). One transaction. Throws StoreError.
  ManifestResult apply(const Manifest& m);

  struct Incoming {
    std::string patient_id;
    std::string session_id;
    std::string stream;
    RowBatch batch;
  };
  struct BatchResult {
    StreamMark mark;     ///< after this batch
    bool stored = true;  ///< false: refused (`error` says why); the mark is unchanged
    std::int64_t rows_added = 0;
    std::string error;
  };
  /// Applies the batches in one transaction, in order; rows at or below a stream's mark are skipped;
  /// a batch that does not continue its stream (after > mark: one before it was lost) is refused.
  std::vector<BatchResult> apply(const std::vector<Incoming>& batches);

  /// The marks of a session's streams (for a home that reconnects).
  std::vector<StreamMark> marks(const std::string& patient_id, const std::string& session_id);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Where a session's copy stands (`armtrack sessions list`).
struct LinkState {
  SessionKey key = 0;
  bool inbound = false;          ///< a copy from a home (the hospital's store); else sent from here
  bool complete = false;         ///< inbound: identical to the home's; outbound: confirmed
  std::int64_t outstanding = 0;  ///< inbound: rows the home has that are not here (-1: unknown)
};
/// Every session's link state; empty for a store that has none (or an older schema).
std::map<SessionKey, LinkState> link_states(const Database& db);

}  // namespace armtrack::store
