#pragma once
// The hospital's index: accounts, patients and their clinicians, the session index with each
// session's metrics, clinicians' notes, web sessions and the audit log, behind one interface.
// open_index() picks the implementation from the location: a file path is SQLite (the embedded
// default), a postgresql:// URI or a libpq "key=value" string is PostgreSQL (libpqxx). Both share
// the SQL of sql_index.cpp and differ in their connection (sqlite_connection.cpp, pg_connection.cpp).
// The session data themselves stay in the recorder's store; sync.hpp fills the index from it.
// Every method is thread-safe and throws IndexError naming the database and what failed.
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace armtrack::portal {

class IndexError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Role { kClinician, kAdmin };
const char* to_string(Role role);
std::optional<Role> parse_role(std::string_view text);

struct Account {
  std::int64_t id = 0;
  std::string name;  ///< login name, [A-Za-z0-9._-]{1,64}
  Role role = Role::kClinician;
  std::string password_phc;  ///< Argon2id PHC string
  bool disabled = false;
  std::int64_t created_ns = 0;
  std::int64_t password_changed_ns = 0;
};

/// True for a valid account name: 1 to 64 of A-Z a-z 0-9 . _ -
bool valid_account_name(std::string_view name);

/// A patient's prescription and the clinician-set alert thresholds.
struct Thresholds {
  int sessions_per_week = 0;         ///< prescribed sessions a week; 0 = none prescribed
  double flexion_drop_deg = 10.0;    ///< alert when peak flexion is this far below the 2-week median
  double poor_data_fraction = 0.20;  ///< alert when more of a session than this is occluded or inertial
  double no_data_hours = 72.0;       ///< alert after this long without data
};

struct Patient {
  std::string code;  ///< pseudonymous code, as on the bus
  Thresholds thresholds;
  std::int64_t created_ns = 0;
};

/// One session as the index knows it: where it is in the store and its figures.
struct SessionSummary {
  std::string patient;
  std::string session_id;
  std::int64_t store_key = 0;  ///< row key in the recorder's store
  std::int64_t t_start_ns = 0;
  std::int64_t t_end_ns = 0;  ///< 0 while open
  std::string status;         ///< "open", "complete", "interrupted"
  std::string pattern;
  std::int64_t t_last_sample_ns = 0;
  bool has_metrics = false;  ///< the figures below are filled
  std::string track;         ///< the store track they come from ("smoothed", "live", ...)
  double duration_s = 0.0;
  double elbow_rom_deg = 0.0;
  double elbow_max_deg = 0.0;  ///< peak elbow flexion
  double shoulder_range_deg = 0.0;
  double shoulder_max_deg = 0.0;
  double sparc = 0.0;
  double ldlj = 0.0;
  double fraction_vision = 0.0;
  double fraction_occluded = 0.0;
  double fraction_inertial = 0.0;
  int repetitions = 0;
  double wrist_path_m = 0.0;
  double peak_speed_mps = 0.0;
};

struct Note {
  std::int64_t id = 0;
  std::string patient;
  std::string author;
  std::int64_t t_ns = 0;
  std::string text;
};

/// A signed-in browser. Only the SHA-256 of the cookie's token is stored.
struct WebSession {
  std::string token_hash;
  std::int64_t account_id = 0;
  std::string csrf;  ///< the CSRF token of this session
  std::int64_t created_ns = 0;
  std::int64_t last_seen_ns = 0;
  std::string address;
};

/// One audit event; the index adds the row id, the UTC time text and the chain hashes.
struct AuditEvent {
  std::int64_t t_ns = 0;
  std::string user;     ///< account name ("" before login, else as typed at a failed login)
  std::string patient;  ///< "" when not about one patient
  std::string session;
  std::string action;  ///< login, logout, view, live, replay, export, note, settings, account, ...
  std::string result;  ///< ok, denied, failed, not-found, locked, ...
  std::string address;
};

struct AuditRow {
  std::int64_t id = 0;
  AuditEvent event;
  std::string t_utc;  ///< ISO 8601 UTC with ms, as hashed
  std::string prev_hash;
  std::string hash;
};

class Index {
 public:
  virtual ~Index() = default;
  /// "SQLite /path/index.db", "PostgreSQL dbname=... host=...".
  virtual std::string describe() const = 0;

  // Accounts. add_account throws IndexError when the name is taken.
  virtual std::int64_t add_account(const Account& account) = 0;
  virtual std::optional<Account> account(std::string_view name) = 0;
  virtual std::optional<Account> account_by_id(std::int64_t id) = 0;
  virtual std::vector<Account> accounts() = 0;
  virtual void set_password(std::int64_t id, const std::string& phc, std::int64_t now_ns) = 0;
  virtual void set_disabled(std::int64_t id, bool disabled) = 0;
  virtual std::string throttle_state(std::int64_t id) = 0;
  virtual void set_throttle_state(std::int64_t id, const std::string& text) = 0;

  // Patients and who may see them.
  virtual void ensure_patient(const std::string& code, std::int64_t now_ns) = 0;
  virtual std::optional<Patient> patient(std::string_view code) = 0;
  virtual std::vector<Patient> patients() = 0;
  virtual void set_thresholds(const std::string& code, const Thresholds& thresholds) = 0;
  virtual void assign(std::int64_t account_id, const std::string& code) = 0;
  virtual void unassign(std::int64_t account_id, const std::string& code) = 0;
  virtual std::vector<std::string> assigned(std::int64_t account_id) = 0;
  virtual bool is_assigned(std::int64_t account_id, std::string_view code) = 0;

  // The session index (newest first).
  virtual void upsert_session(const SessionSummary& session) = 0;
  virtual std::vector<SessionSummary> sessions(
      std::string_view code, std::int64_t from_ns = std::numeric_limits<std::int64_t>::min(),
      std::size_t limit = 100000) = 0;
  virtual std::optional<SessionSummary> session(std::string_view code, std::string_view session_id) = 0;
  /// Every session's (patient, session id, last sample, status, has_metrics), for the sync.
  virtual std::vector<SessionSummary> sync_marks() = 0;
  /// Sessions of `code` started at or after from_ns.
  virtual std::int64_t count_sessions(std::string_view code, std::int64_t from_ns) = 0;

  // Clinicians' notes (newest first).
  virtual std::int64_t add_note(const Note& note) = 0;
  virtual std::vector<Note> notes(std::string_view code, std::size_t limit = 200) = 0;

  // Web sessions.
  virtual void add_web_session(const WebSession& session) = 0;
  virtual std::optional<WebSession> web_session(std::string_view token_hash) = 0;
  virtual void touch_web_session(std::string_view token_hash, std::int64_t now_ns) = 0;
  virtual void delete_web_session(std::string_view token_hash) = 0;
  virtual void delete_web_sessions_of(std::int64_t account_id) = 0;
  /// Removes sessions idle since before idle_before_ns or created before created_before_ns.
  virtual void purge_web_sessions(std::int64_t idle_before_ns, std::int64_t created_before_ns) = 0;

  // The audit log: append-only (the database refuses UPDATE and DELETE), hash-chained.
  virtual std::int64_t append_audit(const AuditEvent& event) = 0;
  virtual std::vector<AuditRow> audit_rows(std::int64_t after_id = 0, std::size_t limit = 1000) = 0;
};

/// Opens (creating the schema when new) the index at `location`: a file path, "sqlite:PATH",
/// "postgresql://..." / "postgres://..." or a libpq connection string ("host=... dbname=...").
std::unique_ptr<Index> open_index(const std::string& location);

/// "2026-12-18T12:45:49.123Z".
std::string utc_text(std::int64_t t_ns);
/// The chain hash of one row: SHA-256 over the previous hash and the row's fields (id and UTC text
/// included), as lower-case hex.
std::string audit_hash(const std::string& prev_hash, std::int64_t id, const std::string& t_utc,
                       const AuditEvent& event);
/// The hash before the first row.
inline const std::string kAuditGenesis(64, '0');

/// What audit verification found.
struct AuditCheck {
  bool ok = true;
  std::int64_t rows = 0;
  std::int64_t first_bad_id = 0;  ///< the first row that does not verify
  std::string why;                ///< plain words: changed, removed before it, inserted
  std::string head_hash;          ///< the last row's hash (keep it to detect a cut tail later)
};
/// Walks the whole log and recomputes the chain.
AuditCheck verify_audit(Index& index);

}  // namespace armtrack::portal
