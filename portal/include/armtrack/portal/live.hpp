#pragma once
// What the portal knows of the sessions running now, fed from the DDS bus (bus.hpp) and read by the
// live pages and their event streams. Pure and thread-safe: tests feed it by hand.
//  - per patient: the open session (SessionInfo), the newest arm states of each track in a ring
//    (30 s at 100 Hz) so that a browser that reconnects gets what it missed, the track's rate,
//    deadline misses and liveliness, the nodes' NodeHealth reports (the home link's among them);
//  - watchers: a callback per open event stream, called (from the bus's thread) on each new sample.
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace armtrack::portal {

enum class LiveTrack { kCausal, kLagged };
const char* to_string(LiveTrack track);

/// ArmState.flags bits the pages read (mirror of the IDL's ARM_*).
inline constexpr std::uint32_t kFlagVisionUsed = 1;
inline constexpr std::uint32_t kFlagOccluded = 2;
inline constexpr std::uint32_t kFlagInertialOnly = 4;
inline constexpr std::uint32_t kFlagPlayback = 8;
inline constexpr std::uint32_t kFlagAmbiguous = 32;

/// One arm state as the pages draw it.
struct LiveSample {
  std::string patient;
  std::string session;
  LiveTrack track = LiveTrack::kCausal;
  std::uint64_t seq = 0;
  std::int64_t t_meas_ns = 0;
  std::int64_t t_recv_ns = 0;
  std::array<double, 3> shoulder{}, elbow{}, wrist{};  ///< m, world frame (z up)
  double flexion_deg = 0.0, elevation_deg = 0.0, plane_deg = 0.0, rotation_deg = 0.0;
  std::uint32_t flags = 0;
  double lag_s = 0.0;
};

/// A node's own report (NodeHealth), as shown on the live page.
struct NodeReport {
  std::string node, topic;
  bool reader = false;
  double rate_hz = 0.0, expected_rate_hz = 0.0;
  std::uint64_t samples = 0, deadline_missed = 0, samples_lost = 0;
  bool alive = false;
  std::uint32_t alarms = 0;
  std::string status;
  std::int64_t t_recv_ns = 0;
};

/// One track's stream state as the portal sees it.
struct TrackState {
  bool present = false;
  double rate_hz = 0.0;  ///< over the last second
  double expected_rate_hz = 100.0;
  std::uint64_t samples = 0;
  std::uint64_t deadline_missed = 0;  ///< DDS requested-deadline-missed for this patient's instance
  bool alive = false;                 ///< liveliness of its writer
  std::int64_t last_recv_ns = 0;
  std::uint64_t last_seq = 0;
};

struct LiveStatus {
  std::string patient;
  std::string session;  ///< the open session ("" = none known)
  bool session_open = false;
  std::string pattern;
  bool playback = false;
  std::array<double, 3> forward_W{1, 0, 0};  ///< the subject's facing direction
  bool online = false;                       ///< arm states within offline_after
  std::int64_t offline_since_ns = 0;         ///< last arm state when offline
  LiveTrack shown = LiveTrack::kCausal;      ///< the track the page shows
  TrackState causal, lagged;
  std::optional<LiveSample> last;  ///< newest sample of the shown track
  std::vector<NodeReport> nodes;   ///< NodeHealth of this patient (the "link" node among them)
};

struct LiveOptions {
  std::size_t ring = 3000;                                   ///< samples kept per track (30 s at 100 Hz)
  std::int64_t offline_after_ns = 1'000'000'000;             ///< no arm state this long: "patient offline"
  std::int64_t lagged_fresh_ns = 1'000'000'000;              ///< the lagged track is shown while this fresh
  std::int64_t forget_after_ns = 10LL * 60 * 1'000'000'000;  ///< drop a silent, closed patient
};

class LiveHub {
 public:
  explicit LiveHub(LiveOptions options = {}) : options_(options) {}

  void on_sample(const LiveSample& sample);
  void on_session(const std::string& patient, const std::string& session, bool open,
                  const std::string& pattern, bool playback, const std::array<double, 3>& forward_W);
  void on_health(const std::string& patient, const NodeReport& report);
  void on_deadline_missed(const std::string& patient, LiveTrack track, std::uint64_t total);
  void on_liveliness(const std::string& patient, LiveTrack track, bool alive);

  /// Patients with an open session or arm states in the last minute.
  std::vector<std::string> live_patients(std::int64_t now_ns) const;
  LiveStatus status(const std::string& patient, std::int64_t now_ns) const;
  /// The track a viewer should show now: lagged while it is fresh, else causal.
  LiveTrack preferred(const std::string& patient, std::int64_t now_ns) const;

  /// Samples of `track` of `session` after `after_seq`, oldest first, at most `max`. `missed` is set
  /// to how many wanted samples the ring no longer holds.
  std::vector<LiveSample> read(const std::string& patient, LiveTrack track, const std::string& session,
                               std::uint64_t after_seq, std::size_t max, std::uint64_t* missed) const;
  /// The newest sample of the track (nullopt when none).
  std::optional<LiveSample> newest(const std::string& patient, LiveTrack track) const;

  /// `wake` is called after each new sample of `patient` (on the feeding thread); returns an id.
  int watch(const std::string& patient, std::function<void()> wake);
  void unwatch(int id);
  std::size_t watchers() const;

 private:
  struct Track {
    TrackState state;
    std::deque<LiveSample> ring;
    std::deque<std::int64_t> recent_recv;  // arrival times of the last second (rate)
  };
  struct Patient {
    LiveStatus info;
    Track causal, lagged;
    std::map<std::string, NodeReport> nodes;  // by node/topic
  };
  Track& track_of(Patient& p, LiveTrack t) { return t == LiveTrack::kLagged ? p.lagged : p.causal; }
  const Track& track_of(const Patient& p, LiveTrack t) const {
    return t == LiveTrack::kLagged ? p.lagged : p.causal;
  }
  LiveTrack preferred_locked(const Patient& p, std::int64_t now_ns) const;

  LiveOptions options_;
  mutable std::mutex m_;
  std::map<std::string, Patient> patients_;
  struct Watcher {
    std::string patient;
    std::function<void()> wake;
  };
  std::map<int, Watcher> watchers_;
  int next_watcher_ = 1;
};

}  // namespace armtrack::portal
