#pragma once
// Internal: binding records to the insert statements of schema.hpp and reading them back.
#include <armtrack/store/records.hpp>

#include "sqlite_util.hpp"

namespace armtrack::store::detail {

void insert(Statement& s, SessionKey key, const ImuRecord& r);
void insert(Statement& s, SessionKey key, const DetectionRecord& r);
void insert(Statement& s, std::int64_t track, const ArmStateRecord& r);
void insert(Statement& s, SessionKey key, const HealthRecord& r);

/// Columns in the order of the table (after the session/track column).
ImuRecord read_imu(const Statement& s, int first_col);
DetectionRecord read_detection(const Statement& s, int first_col);
ArmStateRecord read_arm_state(const Statement& s, int first_col);
HealthRecord read_health(const Statement& s, int first_col);

}  // namespace armtrack::store::detail

namespace armtrack::store::detail {

/// Columns of `sessions` as read by read_session().
inline constexpr const char* kSessionColumns =
    "id, patient_id, session_id, t_start_ns, t_end_ns, status, pattern, software_version, "
    "recorder_version, playback, playback_rate, imu_sensor_id, upper_arm_length_m, forearm_length_m, "
    "shoulder_x, shoulder_y, shoulder_z, imu_segment, side, forward_x, forward_y, forward_z, "
    "camera_id, image_width, image_height, camera_params, t_last_sample_ns";
SessionRow read_session(const Statement& s);
/// Inserts the session with row id `key`, or (same patient and session id) re-opens and updates it.
void upsert_session(sqlite3* db, SessionKey key, const SessionMeta& meta);
/// Marks a session complete (or incomplete, when samples were lost) with its end time.
void close_session(sqlite3* db, SessionKey key, std::int64_t t_end_ns, bool samples_lost = false);

}  // namespace armtrack::store::detail
