#pragma once
// The home's link process: the home's bus (loopback, as the nodes use it) on one side, the link's
// own WAN domain (TCP to the hospital, DDS Security) on the other, in one process of its own, so that
// nothing a node does ever waits on the WAN.
//
// - Live: ArmState decimated to 25 Hz, NodeHealth and SessionInfo of the patient's partition are
//   handed to a sender thread through a queue that drops the oldest when the WAN is slow.
// - Store-and-forward: the forwarder thread copies the home's store to the hospital (forwarder.hpp).
// - Watchdog: a connection that goes silent (no heartbeat from the hospital) or a write that does
//   not return is reported by poll(); the process then starts over (a new TCP connection), which is
//   the one recovery that always works with Cyclone 0.10 (FACTS.md: a TCP stream that did not resume,
//   dds_write blocked 14 s).
#include <armtrack/dds/topic.hpp>
#include <armtrack/link/forwarder.hpp>
#include <armtrack/link/loop_filter.hpp>
#include <armtrack/link/queue.hpp>
#include <armtrack/link/wan_config.hpp>
#include <armtrack/live/health.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <variant>

namespace armtrack::link {

struct HomeLinkOptions {
  std::string patient;                      ///< the home's patient code
  std::string wan_partition;                ///< its partition on the WAN (home.LINKID; "" = patient.CODE)
  std::string hospital_host = "127.0.0.1";  ///< the hospital's address (name or IP)
  std::int64_t hospital_port = 7400;        ///< its link port (the guard)
  std::string db;                           ///< the home's session store
  WanOptions wan;                           ///< domain, security bundle, lease
  ForwarderOptions forward;                 ///< batches, window
  double live_arm_rate_hz = 25.0;           ///< ArmState sent live at most this often (0 = none live)
  double offline_after_s = 4.0;             ///< no heartbeat from the hospital this long: offline
  double watchdog_s = 8.0;       ///< silent this long after being online, or a write this long: stuck
  double health_period_s = 1.0;  ///< the link's own NodeHealth
};

/// Where the home's side of the link stands (its NodeHealth says the same in words).
struct HomeLinkStatus {
  bool online = false;        ///< the hospital's heartbeat is coming
  std::int64_t since_ns = 0;  ///< online or offline since (wall clock)
  ForwarderStats forward;
  std::uint64_t live_sent = 0;     ///< live samples written on the WAN
  std::uint64_t live_dropped = 0;  ///< live samples dropped because the WAN was slow
  bool recorder_running = false;   ///< someone holds the home store's recorder lock
};

class HomeLink {
 public:
  using Log = std::function<void(const std::string&)>;
  /// Creates the local readers, the WAN domain and its entities, and starts the threads. Throws
  /// dds::Error (the caller translates DDS Security refusals, security_notes.hpp) or StoreError.
  HomeLink(HomeLinkOptions o, Log log);
  ~HomeLink();
  HomeLink(const HomeLink&) = delete;
  HomeLink& operator=(const HomeLink&) = delete;

  /// One pass of the main loop, waiting up to `wait` for local samples: live samples to the sender,
  /// the link's NodeHealth, the watchdog. Returns why the link is stuck, when it is.
  std::optional<std::string> poll(std::chrono::milliseconds wait);
  HomeLinkStatus status() const;

 private:
  /// An ArmState instance (a session's stream) that has ended: disposed on the WAN, so that the
  /// hospital's deadline stops with it instead of firing every second until the next session (Cyclone
  /// stops a reader's deadline on a disposed instance, not on an unregistered one).
  struct EndOfStream {
    armtrack_msg_ArmState key;
  };
  using Live =
      std::variant<armtrack_msg_ArmState, armtrack_msg_NodeHealth, armtrack_msg_SessionInfo, EndOfStream>;
  struct Local;
  struct Wan;
  void send_live();
  void forward();
  void forward_once();
  std::int64_t next_try_ns_ = 0;  // forwarder thread: when to look for the home's store again
  void publish_health(std::int64_t now_ns);
  std::optional<std::string> watchdog(std::int64_t now_ns);
  bool heard(std::int64_t now_ns) const;  ///< the hospital's heartbeat is recent
  void end_live_stream();

  HomeLinkOptions o_;
  Log log_;
  std::unique_ptr<Local> local_;
  std::unique_ptr<Wan> wan_;
  std::unique_ptr<Forwarder> forwarder_;
  DropOldestQueue<Live> live_{512};
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> last_hello_ns_{0};
  std::atomic<std::int64_t> write_started_ns_[2] = {0, 0};  // live sender, forwarder: 0 = not writing
  std::atomic<bool> online_{false};
  std::atomic<std::int64_t> since_ns_{0};
  std::atomic<std::uint64_t> live_sent_{0}, live_stale_{0};
  mutable std::mutex fwd_mutex_;
  ForwarderStats fwd_stats_;
  bool was_online_ = false, said_unanswered_ = false;
  std::int64_t last_arm_ns_ = 0, next_health_ns_ = 0, next_nodelay_ns_ = 0;
  bool said_nodelay_ = false;
  std::optional<armtrack_msg_ArmState> live_instance_;  // the ArmState instance being sent live
  std::int64_t live_instance_seen_ns_ = 0;              // when its last sample came (wall clock)
  live::StreamStats arm_stats_;
  LoopFilter loop_;
  std::thread sender_, forwarder_thread_;
};

}  // namespace armtrack::link
