#pragma once
// Internal: the index's schema, version 1, for both dialects ({pk}, {int}, {real} are replaced by
// each dialect's types). Times are integer ns since the Unix epoch.
namespace armtrack::portal::detail {

inline constexpr int kIndexSchemaVersion = 1;

inline constexpr const char* kIndexSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS accounts (
  id {pk}, name TEXT NOT NULL UNIQUE,
  role TEXT NOT NULL CHECK (role IN ('clinician', 'admin')),
  password TEXT NOT NULL, disabled {int} NOT NULL DEFAULT 0,
  created_ns {int} NOT NULL, password_changed_ns {int} NOT NULL, throttle TEXT NOT NULL DEFAULT '');
CREATE TABLE IF NOT EXISTS patients (
  code TEXT PRIMARY KEY, created_ns {int} NOT NULL, sessions_per_week {int} NOT NULL DEFAULT 0,
  flexion_drop_deg {real} NOT NULL DEFAULT 10, poor_data_fraction {real} NOT NULL DEFAULT 0.2,
  no_data_hours {real} NOT NULL DEFAULT 72);
CREATE TABLE IF NOT EXISTS assignments (
  account {int} NOT NULL REFERENCES accounts (id), patient TEXT NOT NULL REFERENCES patients (code),
  PRIMARY KEY (account, patient));
CREATE TABLE IF NOT EXISTS sessions (
  patient TEXT NOT NULL REFERENCES patients (code), session_id TEXT NOT NULL, store_key {int} NOT NULL,
  t_start_ns {int} NOT NULL, t_end_ns {int} NOT NULL, status TEXT NOT NULL, pattern TEXT NOT NULL,
  t_last_sample_ns {int} NOT NULL, has_metrics {int} NOT NULL, track TEXT NOT NULL,
  duration_s {real}, elbow_rom_deg {real}, elbow_max_deg {real}, shoulder_range_deg {real},
  shoulder_max_deg {real}, sparc {real}, ldlj {real}, fraction_vision {real}, fraction_occluded {real},
  fraction_inertial {real}, repetitions {int}, wrist_path_m {real}, peak_speed_mps {real},
  PRIMARY KEY (patient, session_id));
CREATE INDEX IF NOT EXISTS sessions_by_start ON sessions (patient, t_start_ns);
CREATE TABLE IF NOT EXISTS notes (
  id {pk}, patient TEXT NOT NULL REFERENCES patients (code), author TEXT NOT NULL, t_ns {int} NOT NULL,
  text TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS notes_by_patient ON notes (patient, t_ns);
CREATE TABLE IF NOT EXISTS web_sessions (
  token_hash TEXT PRIMARY KEY, account {int} NOT NULL REFERENCES accounts (id), csrf TEXT NOT NULL,
  created_ns {int} NOT NULL, last_seen_ns {int} NOT NULL, address TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS audit (
  id {int} PRIMARY KEY, t_ns {int} NOT NULL, t_utc TEXT NOT NULL, user_name TEXT NOT NULL,
  patient TEXT NOT NULL, session TEXT NOT NULL, action TEXT NOT NULL, result TEXT NOT NULL,
  address TEXT NOT NULL, prev_hash TEXT NOT NULL, hash TEXT NOT NULL);
)sql";

// The audit log refuses every change but INSERT, in the database itself.
inline constexpr const char* kSqliteAppendOnly = R"sql(
CREATE TRIGGER IF NOT EXISTS audit_no_update BEFORE UPDATE ON audit
BEGIN SELECT RAISE(ABORT, 'the audit log is append-only'); END;
CREATE TRIGGER IF NOT EXISTS audit_no_delete BEFORE DELETE ON audit
BEGIN SELECT RAISE(ABORT, 'the audit log is append-only'); END;
)sql";

inline constexpr const char* kPostgresAppendOnly = R"sql(
CREATE OR REPLACE FUNCTION armtrack_audit_append_only() RETURNS trigger LANGUAGE plpgsql AS
$$ BEGIN RAISE EXCEPTION 'the audit log is append-only'; END $$;
DROP TRIGGER IF EXISTS audit_no_change ON audit;
CREATE TRIGGER audit_no_change BEFORE UPDATE OR DELETE ON audit
  FOR EACH ROW EXECUTE FUNCTION armtrack_audit_append_only();
DROP TRIGGER IF EXISTS audit_no_truncate ON audit;
CREATE TRIGGER audit_no_truncate BEFORE TRUNCATE ON audit
  FOR EACH STATEMENT EXECUTE FUNCTION armtrack_audit_append_only();
)sql";

}  // namespace armtrack::portal::detail
