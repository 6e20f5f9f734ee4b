#pragma once
// The hospital's end of the link, one process for every enrolled patient: the WAN domain (its TCP
// listener on loopback, behind the guard), per patient a channel in the partition patient.CODE:
// - store-and-forward: batches into the hospital's store (inbox.hpp), answered with receipts at once
//   and with commits from the store's own thread every commit interval;
// - live: ArmState, NodeHealth and SessionInfo republished onto the hospital's own bus in the same
//   topics and partitions as at home (ArmState with the relayed profile, qos/link_profiles.hpp), so
//   that `armtrack monitor` and the portal work at the hospital as at home;
// - the link's state per patient as NodeHealth (node "link", topic "armtrack/link") on that bus.
#include <armtrack/link/inbox.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/link/rate_limit.hpp>
#include <armtrack/link/wan_config.hpp>

#include <atomic>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace armtrack::link {

/// A home the hospital serves.
struct EnrolledHome {
  std::string patient;        ///< its patient code (the partition patient.CODE on the hospital's bus)
  std::string wan_partition;  ///< its partition on the WAN (home.LINKID; patient.CODE without a PKI)
  std::string subject;        ///< its certificate's subject, for the log ("" without a PKI)
};

struct HospitalLinkOptions {
  std::vector<EnrolledHome> patients;  ///< enrolled homes
  std::string db;                      ///< the hospital's store
  WanOptions wan;                      ///< domain, security bundle (the hospital's), lease
  std::int64_t dds_port = 7401;        ///< Cyclone's own TCP listener, on 127.0.0.1 only
  double commit_interval_s = 0.1;      ///< rows wait at most this long before their commit
  double hello_period_s = 1.0;         ///< heartbeat to every home
  double health_period_s = 1.0;        ///< the link's NodeHealth per patient
  LinkMonitor::Options monitor;        ///< offline after, catching up beyond
  std::string delay_log;               ///< CSV of every live ArmState's delay ("" = none), for analysis
  double max_kbit_per_patient =
      8000;  ///< a home's batches beyond this rate are dropped (sent again); 0 = none
  double max_live_per_patient = 100;  ///< live samples per second per home at most (25 ArmState + health)
};

/// One patient, for the status file and the benchmark.
struct PatientSnapshot {
  std::string patient;
  LinkMonitor::State state = LinkMonitor::State::kNeverSeen;
  std::string status;
  PatientCopy copy;
  std::uint64_t live_arm = 0;         ///< live ArmState samples received
  std::uint64_t live_health = 0;      ///< live NodeHealth samples received
  std::uint64_t deadline_missed = 0;  ///< of the live ArmState reader on the WAN
  std::uint64_t refusals = 0;         ///< samples refused (naming another patient)
  std::uint64_t over_limit = 0;       ///< batches and live samples dropped over the patient's rate limit
  double delay_p50_ms = 0.0, delay_p99_ms = 0.0, delay_max_ms = 0.0;  ///< live delay since the start
  std::uint64_t delay_samples = 0;
  std::int64_t last_heard_ns = 0;
};

class HospitalLink {
 public:
  using Log = std::function<void(const std::string&)>;
  /// Opens the store, creates the WAN domain, the channels and their local writers, starts the
  /// store's thread. Throws dds::Error (DDS Security refusals: security_notes.hpp) or StoreError.
  HospitalLink(HospitalLinkOptions o, Log log);
  ~HospitalLink();
  HospitalLink(const HospitalLink&) = delete;
  HospitalLink& operator=(const HospitalLink&) = delete;

  /// One pass of the main loop: what arrived (waiting up to `wait`), heartbeats, NodeHealth.
  void poll(std::chrono::milliseconds wait);
  std::vector<PatientSnapshot> snapshot() const;
  std::uint64_t epoch() const { return epoch_; }

 private:
  struct Channel;
  struct Wan;
  void commit_loop();
  void take(Channel& c, std::int64_t now);
  void heartbeat(std::int64_t now);

  HospitalLinkOptions o_;
  Log log_;
  std::uint64_t epoch_;
  std::unique_ptr<Inbox> inbox_;
  std::unique_ptr<Wan> wan_;
  std::vector<std::unique_ptr<Channel>> channels_;
  mutable std::mutex mutex_;  // guards the channels' monitors and counters
  std::atomic<bool> stop_{false};
  std::int64_t next_hello_ = 0, next_health_ = 0;
  std::thread committer_;
  std::FILE* delay_log_ = nullptr;
};

}  // namespace armtrack::link
