#pragma once
// Internal: the store's schema (version kSchemaVersion). Times are INTEGER ns since the Unix epoch.
namespace armtrack::store::detail {

inline constexpr const char* kSchemaSql = R"sql(
CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  patient_id TEXT NOT NULL,
  session_id TEXT NOT NULL,
  t_start_ns INTEGER NOT NULL,
  t_end_ns INTEGER NOT NULL DEFAULT 0,
  status TEXT NOT NULL CHECK (status IN ('open', 'complete', 'interrupted', 'incomplete')),
  pattern TEXT NOT NULL DEFAULT '',
  software_version TEXT NOT NULL DEFAULT '',
  recorder_version TEXT NOT NULL DEFAULT '',
  playback INTEGER NOT NULL DEFAULT 0,
  playback_rate REAL NOT NULL DEFAULT 0,
  imu_sensor_id INTEGER NOT NULL DEFAULT 0,
  upper_arm_length_m REAL, forearm_length_m REAL,
  shoulder_x REAL, shoulder_y REAL, shoulder_z REAL,
  imu_segment TEXT, side TEXT,
  forward_x REAL, forward_y REAL, forward_z REAL,
  camera_id INTEGER, image_width INTEGER, image_height INTEGER,
  camera_params TEXT,  -- K (9, row-major), dist (5), R_cw (9, row-major), t_cw (3), space separated
  t_last_sample_ns INTEGER NOT NULL DEFAULT 0,
  UNIQUE (patient_id, session_id)
);
CREATE TABLE imu_samples (
  session INTEGER NOT NULL, sensor_id INTEGER, seq INTEGER,
  t_meas_ns INTEGER NOT NULL, t_recv_ns INTEGER NOT NULL,
  qw REAL, qx REAL, qy REAL, qz REAL, fx REAL, fy REAL, fz REAL, gx REAL, gy REAL, gz REAL,
  mx REAL, my REAL, mz REAL, has_mag INTEGER, flags INTEGER
);
CREATE INDEX imu_by_session ON imu_samples (session, t_meas_ns);
CREATE TABLE detections (
  session INTEGER NOT NULL, camera_id INTEGER, frame_number INTEGER,
  t_exposure_ns INTEGER NOT NULL, t_recv_ns INTEGER NOT NULL, exposure_duration_ns INTEGER,
  state INTEGER, u_px REAL, v_px REAL, blob_area_px REAL, ellipse_major_px REAL,
  ellipse_minor_px REAL, ellipse_angle_deg REAL, confidence REAL
);
CREATE INDEX detections_by_session ON detections (session, t_exposure_ns);
CREATE TABLE arm_tracks (
  id INTEGER PRIMARY KEY, session INTEGER NOT NULL, name TEXT NOT NULL, method TEXT NOT NULL,
  settings TEXT NOT NULL DEFAULT '', created_ns INTEGER NOT NULL,
  UNIQUE (session, name)
);
CREATE TABLE arm_states (
  track INTEGER NOT NULL, seq INTEGER, t_meas_ns INTEGER NOT NULL, t_recv_ns INTEGER NOT NULL,
  t_input_source_ns INTEGER,
  wx REAL, wy REAL, wz REAL, ex REAL, ey REAL, ez REAL, sx REAL, sy REAL, sz REAL,
  vx REAL, vy REAL, vz REAL,
  c0 REAL, c1 REAL, c2 REAL, c3 REAL, c4 REAL, c5 REAL, c6 REAL, c7 REAL, c8 REAL,
  flexion_deg REAL, elevation_deg REAL, plane_deg REAL, rotation_deg REAL,
  method INTEGER, flags INTEGER, constraint_residual_m REAL,
  ce0 REAL, ce1 REAL, ce2 REAL, ce3 REAL, ce4 REAL, ce5 REAL, ce6 REAL, ce7 REAL, ce8 REAL
);
CREATE INDEX arm_states_by_track ON arm_states (track, t_meas_ns);
CREATE TABLE node_health (
  session INTEGER NOT NULL, node TEXT, topic TEXT, t_ns INTEGER NOT NULL, t_recv_ns INTEGER NOT NULL,
  reader INTEGER, rate_hz REAL, expected_rate_hz REAL, samples INTEGER, deadline_missed INTEGER,
  alive INTEGER, matched INTEGER, samples_lost INTEGER, samples_rejected INTEGER,
  latency_p50_us REAL, latency_p99_us REAL, latency_max_us REAL, alarms INTEGER, status TEXT
);
CREATE INDEX node_health_by_session ON node_health (session, t_ns);
)sql";

// Schema 1 -> 2: the elbow's position covariance (ArmState.cov_elbow_W, row-major), appended so that
// `SELECT *` reads migrated and new files alike; states recorded before read as 0.
inline constexpr const char* kMigrate1To2Sql = R"sql(
ALTER TABLE arm_states ADD COLUMN ce0 REAL; ALTER TABLE arm_states ADD COLUMN ce1 REAL;
ALTER TABLE arm_states ADD COLUMN ce2 REAL; ALTER TABLE arm_states ADD COLUMN ce3 REAL;
ALTER TABLE arm_states ADD COLUMN ce4 REAL; ALTER TABLE arm_states ADD COLUMN ce5 REAL;
ALTER TABLE arm_states ADD COLUMN ce6 REAL; ALTER TABLE arm_states ADD COLUMN ce7 REAL;
ALTER TABLE arm_states ADD COLUMN ce8 REAL;
)sql";

// Schema 3: the home-to-hospital link's bookkeeping (store/replication.hpp). The link copies rows
// unchanged; these tables say how far each copy has got. A home cursor is the rowid of a row in the
// home's table (rows are appended, so "every row after cursor c" is what is left to send).
inline constexpr const char* kLinkSchemaSql = R"sql(
CREATE TABLE IF NOT EXISTS link_inbound (
  session INTEGER NOT NULL,                -- sessions.id in this (the hospital's) store
  stream TEXT NOT NULL,                    -- 'imu', 'detection', 'health', 'arm:<track name>'
  home_cursor INTEGER NOT NULL DEFAULT 0,  -- every row of the home's up to this cursor is stored here
  rows INTEGER NOT NULL DEFAULT 0,         -- rows of the stream stored here
  home_rows INTEGER NOT NULL DEFAULT -1,   -- rows at the home, as of its latest manifest (-1: unknown)
  home_last INTEGER NOT NULL DEFAULT 0,    -- the home's last cursor, as of its latest manifest
  home_checksum INTEGER NOT NULL DEFAULT 0,  -- the home's checksum of the stream (final manifests)
  PRIMARY KEY (session, stream)
);
CREATE TABLE IF NOT EXISTS link_sessions (
  session INTEGER PRIMARY KEY,             -- a session copied from a home into this store
  state TEXT NOT NULL CHECK (state IN ('catching-up', 'complete')),
  home_final INTEGER NOT NULL DEFAULT 0,   -- the session ended at the home: its totals are final
  t_update_ns INTEGER NOT NULL DEFAULT 0,  -- last batch or manifest applied
  t_complete_ns INTEGER NOT NULL DEFAULT 0 -- when the copy was checked identical to the home's
);
CREATE TABLE IF NOT EXISTS link_outbound (
  session INTEGER NOT NULL,                -- sessions.id in this (the home's) store
  stream TEXT NOT NULL,
  rows INTEGER NOT NULL,                   -- rows the hospital confirmed, checksum identical
  last INTEGER NOT NULL,                   -- last cursor confirmed
  t_confirmed_ns INTEGER NOT NULL,
  PRIMARY KEY (session, stream)
);
)sql";

inline constexpr const char* kInsertImu =
    "INSERT INTO imu_samples VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";
inline constexpr const char* kInsertDetection = "INSERT INTO detections VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)";
inline constexpr const char* kInsertArmState =
    "INSERT INTO arm_states VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,"
    "?,?,?,?,?,?,?,?,?)";
inline constexpr const char* kInsertHealth =
    "INSERT INTO node_health VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";

}  // namespace armtrack::store::detail
