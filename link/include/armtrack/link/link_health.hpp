#pragma once
// The link's state in NodeHealth, for `armtrack monitor`, the recorder and the portal: at the home
// (node "home-link") and at the hospital, per patient (node "link", topic "armtrack/link"): connected,
// catching up with the samples outstanding, or offline since when. Pure: the caller passes the clock.
#include <armtrack/dds/types.hpp>
#include <armtrack/link/home_link.hpp>
#include <armtrack/link/inbox.hpp>
#include <armtrack/link/loop_filter.hpp>
#include <armtrack/live/health.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace armtrack::link {

/// NodeHealth.alarms bits of the link's entries (beside live::kAlarm*: 1 offline, 2 rate low, 4 errors).
inline constexpr std::uint32_t kAlarmCatchingUp = 8;       ///< samples outstanding beyond the trickle
inline constexpr std::uint32_t kAlarmHomeNodeSilent = 16;  ///< a node of the home stopped reporting

/// The topic name the link's state is reported under.
inline constexpr const char* kLinkTopic = "armtrack/link";

/// The one LinkBatch sample of an Outgoing (its payload points into `o`, which must outlive it).
armtrack_msg_LinkBatch to_sample(const std::string& patient, const Outgoing& o);

/// The home link's NodeHealth: the fusion's ArmState it reads, the link, the store's recorder.
std::vector<armtrack_msg_NodeHealth> home_health(const std::string& patient, live::StreamStats& arm,
                                                 const HomeLinkStatus& st, const std::string& db,
                                                 std::int64_t now_ns);

/// Delays in 1 ms bins up to 10 s (beyond: one bin): percentiles over a whole run in constant memory.
class DelayHistogram {
 public:
  void add(std::int64_t delay_ns);
  /// The p-quantile (p in [0, 1]), ns, to the bin's upper edge; 0 when empty.
  double percentile(double p) const;
  std::int64_t max() const { return max_; }
  std::uint64_t count() const { return count_; }

 private:
  static constexpr std::size_t kBins = 10001;
  std::vector<std::uint64_t> bins_ = std::vector<std::uint64_t>(kBins, 0);
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
};

/// "12:03:04 UTC" of a wall-clock time.
std::string clock_text(std::int64_t t_ns);

/// The hospital's view of one home's link.
class LinkMonitor {
 public:
  struct Options {
    double offline_after_s = 4.0;          ///< nothing heard from the home this long: offline
    std::int64_t catching_up_rows = 2000;  ///< outstanding beyond this (about 6 s of a session): catching up
    double node_silent_s = 5.0;            ///< a home node's NodeHealth missing this long: silent
  };
  enum class State { kNeverSeen, kConnected, kCatchingUp, kOffline };

  LinkMonitor(std::string patient, Options o);
  /// Anything from the home (a live sample, a batch) at `now_ns`.
  void on_heard(std::int64_t now_ns);
  /// A live ArmState measured at `t_meas_ns` reached the hospital at `now_ns`.
  void on_live_arm(std::int64_t t_meas_ns, std::int64_t now_ns);
  /// A NodeHealth of node `node` of the home.
  void on_home_health(const std::string& node, std::int64_t now_ns);
  void set_copy(const PatientCopy& c) { copy_ = c; }
  void set_deadline_missed(std::uint64_t n) { arm_.deadline_missed = n; }
  void set_refusals(std::uint64_t n) { refusals_ = n; }

  State state(std::int64_t now_ns) const;
  /// "connected; live 25.0 Hz, delay p50 62 ms p99 140 ms", "catching up: 12345 samples
  /// outstanding (2 sessions)", "offline since 12:03:04 UTC (61 s)".
  std::string status(std::int64_t now_ns) const;
  /// The NodeHealth of this period (node "link", topic kLinkTopic); resets the rate and delay window.
  armtrack_msg_NodeHealth health(std::int64_t now_ns);
  /// Live delay of this period (µs); NaN when none.
  double delay_p50_us() const { return arm_.latency_us.percentile(0.5); }
  double delay_p99_us() const { return arm_.latency_us.percentile(0.99); }
  const std::string& patient() const { return patient_; }
  /// When the home was last heard of (0: never).
  std::int64_t last_heard_ns() const { return last_heard_; }

 private:
  std::vector<std::string> silent_nodes(std::int64_t now_ns) const;
  std::string patient_;
  Options o_;
  std::int64_t last_heard_ = 0;
  live::StreamStats arm_;
  double last_rate_ = 0.0, last_p50_ = 0.0, last_p99_ = 0.0;
  PatientCopy copy_;
  std::uint64_t refusals_ = 0;
  std::map<std::string, std::int64_t> nodes_;  // home node -> last NodeHealth
};

const char* to_string(LinkMonitor::State s);

}  // namespace armtrack::link
