#pragma once
// The hospital's side of store-and-forward, for every home: LinkBatch in, LinkAck out. A batch is
// answered at once with its receipt (the home's flow window runs on those); queued rows and
// manifests are applied by commit(), called every commit interval on the store's own thread, in one
// transaction, and answered with the streams' new marks, a session's completion, or a request to
// send a stream again. No DDS entities here (see forwarder.hpp).
#include <armtrack/dds/types.hpp>
#include <armtrack/store/replication.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace armtrack::link {

/// Where one patient's copy stands at the hospital.
struct PatientCopy {
  std::int64_t outstanding = 0;          ///< rows at the home not yet stored here (sessions announced)
  std::size_t sessions_catching_up = 0;  ///< announced sessions not yet complete here
  std::uint64_t sessions_completed = 0;  ///< completed (checked identical) since the start
  std::uint64_t rows_stored = 0;         ///< rows stored since the start
  std::uint64_t batches = 0;             ///< batches received since the start
  std::uint64_t payload_bytes = 0;       ///< their payload bytes
};

class Inbox {
 public:
  /// Opens (creating) the hospital's store and takes its recorder lock. Throws StoreError.
  Inbox(const std::filesystem::path& db, std::uint64_t epoch);

  /// A batch or manifest from `patient`'s partition (the caller checked the sample names that patient).
  /// Queues it and returns its receipt. Thread-safe.
  armtrack_msg_LinkAck receive(const std::string& patient, const armtrack_msg_LinkBatch& b);
  /// Applies what is queued; returns the acknowledgements to write. Call from one thread.
  std::vector<armtrack_msg_LinkAck> commit();
  /// Per patient. Thread-safe.
  std::map<std::string, PatientCopy> patients() const;
  /// Refusals and mismatches since the last call, in plain words. Thread-safe.
  std::vector<std::string> take_notes();
  std::uint64_t epoch() const { return epoch_; }

 private:
  struct Queued {
    std::string patient;
    std::string session_id;
    std::string stream;
    armtrack_msg_LinkBatchKind kind;
    std::int64_t after, last;
    std::uint32_t rows, codec, raw_size;
    std::vector<std::uint8_t> payload;
  };
  struct SessionCopy {
    std::map<std::string, std::pair<std::int64_t, std::int64_t>> streams;  // home rows, rows here
    bool complete = false;
  };
  armtrack_msg_LinkAck ack(const std::string& patient, const std::string& session, const std::string& stream,
                           armtrack_msg_LinkAckState state) const;
  void apply_manifest(const Queued& q, std::vector<armtrack_msg_LinkAck>& acks);
  void note(const std::string& patient, const std::string& text);
  std::vector<std::uint8_t> payload_of(const Queued& q);

  store::ReplicationSink sink_;
  std::uint64_t epoch_;
  mutable std::mutex mutex_;
  std::vector<Queued> queue_;
  std::vector<std::string> notes_;
  std::map<std::string, PatientCopy> patients_;
  std::map<std::pair<std::string, std::string>, SessionCopy> sessions_;  // guarded by mutex_
};

}  // namespace armtrack::link
