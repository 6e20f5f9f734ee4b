#pragma once
// The home's store-and-forward: what to send the hospital next, from the home's store. Every session
// the hospital has not confirmed is offered by its manifest; the hospital answers with its marks
// (COMMITTED per stream), and the forwarder sends the rows after them in batches, as the flow window
// allows (flow.hpp). Receipts drive the window, commits move the marks, a batch whose receipt does
// not come back in time sends the forwarder back to the marks (go-back-N: the hospital skips what it
// has). A session that has ended is offered with its checksums; the hospital's COMPLETE ends it here
// (the store remembers, link_outbound). A new hospital epoch (it restarted) starts over from its marks.
//
// No DDS entities here: the caller writes what next() returns and passes in what arrives, so that the
// protocol is tested against a ReplicationSink without a network.
#include <armtrack/dds/types.hpp>
#include <armtrack/link/flow.hpp>
#include <armtrack/store/replication.hpp>

#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace armtrack::link {

struct ForwarderOptions {
  std::size_t batch_bytes = 16 * 1024;  ///< encoded rows per batch at most, before zstd (~30 ms of 2 Mbit/s)
  std::size_t batch_rows = 4000;        ///< rows per batch at most
  int zstd_level = 3;                   ///< 1 (fast) .. 19 (small)
  std::chrono::milliseconds scan_period{1000};  ///< the store is scanned for sessions and totals this often
  std::chrono::milliseconds trickle_period{1000};    ///< a running session's new rows go out this often
  std::chrono::milliseconds manifest_period{3000};   ///< an unfinished session's manifest is repeated
  std::chrono::milliseconds retransmit_after{4000};  ///< no receipt of a batch by then: back to the marks
  FlowOptions flow;                                  ///< the window in front of the live stream
};

/// One LinkBatch to write.
struct Outgoing {
  armtrack_msg_LinkBatchKind kind = armtrack_msg_LINK_ROWS;
  std::string session_id;
  std::string stream;  ///< "" for a manifest
  std::int64_t after = 0;
  std::int64_t last = 0;
  std::uint32_t rows = 0;
  std::uint64_t batch_id = 0;
  std::uint32_t codec = armtrack_msg_LINK_CODEC_ZSTD;
  std::uint32_t raw_size = 0;
  std::vector<std::uint8_t> payload;
};

struct ForwarderStats {
  std::int64_t outstanding = 0;          ///< rows at home the hospital has not committed (known sessions)
  std::size_t sessions_pending = 0;      ///< sessions not yet confirmed complete
  std::uint64_t sessions_completed = 0;  ///< confirmed complete by this process
  std::uint64_t batches = 0, manifests = 0;
  std::uint64_t rows_sent = 0;
  std::uint64_t payload_bytes = 0;  ///< batch and manifest payloads written (compressed)
  std::uint64_t raw_bytes = 0;      ///< the same before compression
  std::uint64_t go_backs = 0;       ///< times the forwarder went back to the hospital's marks
  std::uint64_t resends = 0;        ///< streams the hospital asked again (checksum differed)
  std::size_t window = 0, in_flight = 0;
  std::chrono::nanoseconds base_rtt{0}, queueing{0};
  double pace_bytes_s = 0;  ///< batches paced to this (90 % of the hospital's limit; 0 = not paced)
};

class Forwarder {
 public:
  using Clock = std::chrono::steady_clock;
  /// Reads the home's store at `db` (it must exist). Throws StoreError.
  Forwarder(const std::filesystem::path& db, std::string patient, ForwarderOptions o = {});

  /// A heartbeat of the hospital: the first one, or one of a new epoch (a restarted hospital),
  /// starts over: manifests out, marks awaited, nothing in flight. `limit_bytes_s` is the
  /// hospital's backfill limit for this patient (payload bytes a second, 0 = none): batches are
  /// paced to 90 % of it, since what goes over it is dropped there and costs a retransmit timeout.
  void on_hello(std::uint64_t epoch, std::uint64_t limit_bytes_s = 0, Clock::time_point now = Clock::now());
  /// A receipt, commit, completion or resend of the hospital.
  void on_ack(const armtrack_msg_LinkAck& ack, Clock::time_point now);
  /// The hospital is gone: nothing is in flight any more; sending resumes at its next hello.
  void on_offline();
  /// What to write now: due manifests, then batches while the window allows.
  std::vector<Outgoing> next(Clock::time_point now);
  ForwarderStats stats() const;

 private:
  struct Stream {
    std::int64_t home_rows = 0, home_last = 0;  // at the home, as of the last scan
    std::int64_t committed = 0, rows_here = 0;  // at the hospital, as of its last COMMITTED
    std::int64_t sent = 0;                      // cursor of the last row written
    bool marked = false;                        // the hospital has told its mark since the hello
    Clock::time_point last_read{};              // a running session: when its new rows were last read
  };
  struct Session {
    store::SessionKey key = 0;
    std::string id;
    bool open = true;
    store::Manifest manifest;  // the latest, as sent
    bool final_sent = false;   // a final manifest (with checksums) has been built
    bool changed = true;       // the manifest differs from the one last sent
    Clock::time_point last_manifest{};
    std::map<std::string, Stream> streams;
    std::size_t turn = 0;              // the stream whose turn it is to send (they take turns)
    Clock::time_point next_trickle{};  // a running session: its next stream's rows not before this
  };
  struct InFlight {
    std::uint64_t batch_id;
    std::size_t bytes;
    Clock::time_point sent;
    bool received = false;
  };

  void scan(Clock::time_point now);
  void refresh(Session& s);
  void send_manifest(Session& s, Clock::time_point now, std::vector<Outgoing>& out);
  bool send_batch(Session& s, const std::string& name, Stream& st, Clock::time_point now,
                  std::vector<Outgoing>& out);
  void go_back();
  bool paced_out(Clock::time_point now);
  void spend(std::size_t payload_bytes) { pace_tokens_ -= static_cast<double>(payload_bytes); }
  Session* by_id(const std::string& session_id);

  store::ReplicationSource source_;
  std::string patient_;
  ForwarderOptions o_;
  FlowWindow window_;
  std::map<store::SessionKey, Session> sessions_;
  std::deque<InFlight> in_flight_;
  std::optional<std::uint64_t> epoch_;
  bool online_ = false;
  Clock::time_point last_scan_{};
  std::uint64_t next_batch_id_ = 1;
  // Pacing to the hospital's limit: a token bucket of payload bytes (may run into debt by one batch).
  double pace_rate_ = 0, pace_tokens_ = 0;
  Clock::time_point pace_last_{};
  ForwarderStats stats_;
};

}  // namespace armtrack::link
