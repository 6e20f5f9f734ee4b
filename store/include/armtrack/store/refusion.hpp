#pragma once
// Re-fusion: a recorded session's raw streams (ImuSample, Detection) through the estimator again,
// with other settings or the offline smoother; the result is stored as a new arm-state track of the
// same session (the live track is kept).
#include <armtrack/estimator/types.hpp>
#include <armtrack/store/database.hpp>

#include <optional>
#include <string>

namespace armtrack::store {

struct RefusionOptions {
  std::optional<est::Method> method;  ///< default: ekf-lm for a forearm IMU, deterministic for upper arm
  bool smooth = false;                ///< fixed-interval (RTS) smoother over the whole session
  std::string name;                   ///< track name; "" = "refusion-N"
};

struct RefusionResult {
  std::int64_t track_id = 0;
  std::string track_name;
  std::string method;  ///< e.g. "ekf-lm+smooth"
  std::size_t states = 0;
  double seconds = 0.0;  ///< wall time of the fusion
};

/// Runs the estimator over the session and stores the track. Throws StoreError (no IMU samples,
/// unknown session, estimator failure).
RefusionResult refuse_session(Database& db, SessionKey key, const RefusionOptions& options);

/// The track a report uses when none is named. The causal live track can be tens of centimetres off
/// where the filter took the wrong root (an elbow range of 119 deg for a true 34 deg, on a simulated
/// circle); the smoother's is several times closer. So: the newest smoothed track; else, for a
/// finished session with a forearm IMU, a smoothed re-fusion made now and stored as "smoothed" (so
/// the next report finds it); else the newest track ("" when there is none). `made` is set when a
/// re-fusion ran; `why_not` says why one could not be made (its failure), else stays empty.
std::string report_track(Database& db, SessionKey key, std::optional<RefusionResult>* made,
                         std::string* why_not);

const char* method_name(est::Method method);
std::optional<est::Method> parse_method(const std::string& name);

}  // namespace armtrack::store
