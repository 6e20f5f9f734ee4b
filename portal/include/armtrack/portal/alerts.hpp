#pragma once
// The alert rules of the patients page, pure, with the thresholds the clinician sets per patient:
//  - plan:    fewer sessions this week than prescribed, pro rata: by a given moment of the week the
//             patient should have done floor(prescribed x elapsed share of the week) sessions
//             (so that on Monday morning nobody is behind, and on Sunday night the whole plan counts);
//  - flexion: the last session's peak elbow flexion is flexion_drop_deg or more below the median
//             peak of the sessions of the two weeks before it;
//  - data:    more than poor_data_fraction of the last session occluded or inertial only;
//  - silence: no data for no_data_hours (or none ever).
// Weeks start on Monday 00:00 UTC.
#include <armtrack/portal/index.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace armtrack::portal {

struct Alert {
  std::string kind;  ///< "plan", "flexion", "data", "silence"
  std::string text;  ///< plain words for the clinician
};

/// Monday 00:00 UTC of the week holding t_ns.
std::int64_t week_start_ns(std::int64_t t_ns);

/// The alerts of one patient. `recent` holds at least the sessions of the last 15 days, newest
/// first (more is fine); `newest` the patient's newest session of all (nullptr when none), for the
/// silence rule; `this_week` the sessions started since week_start_ns(now_ns).
std::vector<Alert> evaluate_alerts(const Thresholds& thresholds, const std::vector<SessionSummary>& recent,
                                   const SessionSummary* newest, std::int64_t this_week, std::int64_t now_ns);

/// floor(prescribed x elapsed share of the week) at now_ns.
int sessions_expected_by(int prescribed, std::int64_t now_ns);

}  // namespace armtrack::portal
