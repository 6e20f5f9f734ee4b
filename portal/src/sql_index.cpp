// The index over an SQL connection: the same statements for SQLite and PostgreSQL.
#include <mutex>

#include "sql_connection.hpp"
#include "sql_schema.hpp"

namespace armtrack::portal::detail {

namespace {

std::string with_types(std::string sql, Dialect d) {
  const bool pg = d == Dialect::kPostgres;
  auto replace = [&](const std::string& from, const std::string& to) {
    for (std::size_t p; (p = sql.find(from)) != std::string::npos;) sql.replace(p, from.size(), to);
  };
  replace("{pk}", pg ? "BIGSERIAL PRIMARY KEY" : "INTEGER PRIMARY KEY");
  replace("{int}", pg ? "BIGINT" : "INTEGER");
  replace("{real}", pg ? "DOUBLE PRECISION" : "REAL");
  return sql;
}

constexpr const char* kAccountColumns = "id, name, role, password, disabled, created_ns, password_changed_ns";
constexpr const char* kSessionColumns =
    "patient, session_id, store_key, t_start_ns, t_end_ns, status, pattern, t_last_sample_ns, has_metrics, "
    "track, duration_s, elbow_rom_deg, elbow_max_deg, shoulder_range_deg, shoulder_max_deg, sparc, ldlj, "
    "fraction_vision, fraction_occluded, fraction_inertial, repetitions, wrist_path_m, peak_speed_mps";

Account read_account(const Row& r) {
  Account a;
  a.id = as_i64(r[0]);
  a.name = as_text(r[1]);
  a.role = parse_role(as_text(r[2])).value_or(Role::kClinician);
  a.password_phc = as_text(r[3]);
  a.disabled = as_i64(r[4]) != 0;
  a.created_ns = as_i64(r[5]);
  a.password_changed_ns = as_i64(r[6]);
  return a;
}

SessionSummary read_session(const Row& r) {
  SessionSummary s;
  s.patient = as_text(r[0]);
  s.session_id = as_text(r[1]);
  s.store_key = as_i64(r[2]);
  s.t_start_ns = as_i64(r[3]);
  s.t_end_ns = as_i64(r[4]);
  s.status = as_text(r[5]);
  s.pattern = as_text(r[6]);
  s.t_last_sample_ns = as_i64(r[7]);
  s.has_metrics = as_i64(r[8]) != 0;
  s.track = as_text(r[9]);
  double* f[] = {
      &s.duration_s, &s.elbow_rom_deg, &s.elbow_max_deg,   &s.shoulder_range_deg, &s.shoulder_max_deg,
      &s.sparc,      &s.ldlj,          &s.fraction_vision, &s.fraction_occluded,  &s.fraction_inertial};
  for (std::size_t i = 0; i < 10; ++i) *f[i] = as_f64(r[10 + i]);
  s.repetitions = static_cast<int>(as_i64(r[20]));
  s.wrist_path_m = as_f64(r[21]);
  s.peak_speed_mps = as_f64(r[22]);
  return s;
}

Patient read_patient(const Row& r) {
  Patient p;
  p.code = as_text(r[0]);
  p.created_ns = as_i64(r[1]);
  p.thresholds.sessions_per_week = static_cast<int>(as_i64(r[2]));
  p.thresholds.flexion_drop_deg = as_f64(r[3]);
  p.thresholds.poor_data_fraction = as_f64(r[4]);
  p.thresholds.no_data_hours = as_f64(r[5]);
  return p;
}

class SqlIndex final : public Index {
 public:
  explicit SqlIndex(std::unique_ptr<SqlConnection> c) : c_(std::move(c)) {
    const bool pg = c_->dialect() == Dialect::kPostgres;
    // Two portal processes starting together on one PostgreSQL database take turns.
    c_->script(std::string(pg ? "SELECT pg_advisory_xact_lock(1095914064);\n" : "") +
               with_types(kIndexSchema, c_->dialect()) + (pg ? kPostgresAppendOnly : kSqliteAppendOnly));
    const auto v = c_->query("SELECT value FROM meta WHERE key = 'schema_version'");
    if (v.empty()) {
      c_->query("INSERT INTO meta (key, value) VALUES ('schema_version', ?) ON CONFLICT (key) DO NOTHING",
                {std::to_string(kIndexSchemaVersion)});
    } else if (std::stoi(as_text(v[0][0])) > kIndexSchemaVersion) {
      throw IndexError(c_->describe() + " has index schema version " + as_text(v[0][0]) +
                       ", newer than this armtrack's " + std::to_string(kIndexSchemaVersion) +
                       ": update armtrack");
    }
  }

  std::string describe() const override { return c_->describe(); }

  std::int64_t add_account(const Account& a) override {
    std::lock_guard lock(m_);
    if (!c_->query("SELECT id FROM accounts WHERE name = ?", {a.name}).empty())
      throw IndexError("there is already an account named '" + a.name + "'");
    const auto r = c_->query(
        "INSERT INTO accounts (name, role, password, disabled, created_ns, password_changed_ns) VALUES "
        "(?, ?, ?, ?, ?, ?) RETURNING id",
        {a.name, std::string(to_string(a.role)), a.password_phc, std::int64_t{a.disabled}, a.created_ns,
         a.password_changed_ns});
    return as_i64(r.at(0).at(0));
  }
  std::optional<Account> account(std::string_view name) override {
    return one_account(std::string("SELECT ") + kAccountColumns + " FROM accounts WHERE name = ?",
                       std::string(name));
  }
  std::optional<Account> account_by_id(std::int64_t id) override {
    return one_account(std::string("SELECT ") + kAccountColumns + " FROM accounts WHERE id = ?", id);
  }
  std::vector<Account> accounts() override {
    std::lock_guard lock(m_);
    std::vector<Account> out;
    for (const auto& r : c_->query(std::string("SELECT ") + kAccountColumns + " FROM accounts ORDER BY name"))
      out.push_back(read_account(r));
    return out;
  }
  void set_password(std::int64_t id, const std::string& phc, std::int64_t now_ns) override {
    run("UPDATE accounts SET password = ?, password_changed_ns = ? WHERE id = ?", {phc, now_ns, id});
  }
  void set_disabled(std::int64_t id, bool disabled) override {
    run("UPDATE accounts SET disabled = ? WHERE id = ?", {std::int64_t{disabled}, id});
  }
  std::string throttle_state(std::int64_t id) override {
    std::lock_guard lock(m_);
    const auto r = c_->query("SELECT throttle FROM accounts WHERE id = ?", {id});
    return r.empty() ? "" : as_text(r[0][0]);
  }
  void set_throttle_state(std::int64_t id, const std::string& text) override {
    run("UPDATE accounts SET throttle = ? WHERE id = ?", {text, id});
  }

  void ensure_patient(const std::string& code, std::int64_t now_ns) override {
    run("INSERT INTO patients (code, created_ns) VALUES (?, ?) ON CONFLICT (code) DO NOTHING",
        {code, now_ns});
  }
  std::optional<Patient> patient(std::string_view code) override {
    std::lock_guard lock(m_);
    const auto r = c_->query(std::string(kPatientSelect) + " WHERE code = ?", {std::string(code)});
    if (r.empty()) return std::nullopt;
    return read_patient(r[0]);
  }
  std::vector<Patient> patients() override {
    std::lock_guard lock(m_);
    std::vector<Patient> out;
    for (const auto& r : c_->query(std::string(kPatientSelect) + " ORDER BY code"))
      out.push_back(read_patient(r));
    return out;
  }
  void set_thresholds(const std::string& code, const Thresholds& t) override {
    run("UPDATE patients SET sessions_per_week = ?, flexion_drop_deg = ?, poor_data_fraction = ?, "
        "no_data_hours = ? WHERE code = ?",
        {std::int64_t{t.sessions_per_week}, t.flexion_drop_deg, t.poor_data_fraction, t.no_data_hours, code});
  }
  void assign(std::int64_t account_id, const std::string& code) override {
    run("INSERT INTO assignments (account, patient) VALUES (?, ?) ON CONFLICT (account, patient) DO NOTHING",
        {account_id, code});
  }
  void unassign(std::int64_t account_id, const std::string& code) override {
    run("DELETE FROM assignments WHERE account = ? AND patient = ?", {account_id, code});
  }
  std::vector<std::string> assigned(std::int64_t account_id) override {
    std::lock_guard lock(m_);
    std::vector<std::string> out;
    for (const auto& r :
         c_->query("SELECT patient FROM assignments WHERE account = ? ORDER BY patient", {account_id}))
      out.push_back(as_text(r[0]));
    return out;
  }
  bool is_assigned(std::int64_t account_id, std::string_view code) override {
    std::lock_guard lock(m_);
    return !c_->query("SELECT 1 FROM assignments WHERE account = ? AND patient = ?",
                      {account_id, std::string(code)})
                .empty();
  }

  void upsert_session(const SessionSummary& s) override;
  std::vector<SessionSummary> sessions(std::string_view code, std::int64_t from_ns,
                                       std::size_t limit) override {
    return session_query(
        std::string("SELECT ") + kSessionColumns +
            " FROM sessions WHERE patient = ? AND t_start_ns >= ? ORDER BY t_start_ns DESC LIMIT ?",
        {std::string(code), from_ns, static_cast<std::int64_t>(limit)});
  }
  std::optional<SessionSummary> session(std::string_view code, std::string_view id) override {
    auto v = session_query(
        std::string("SELECT ") + kSessionColumns + " FROM sessions WHERE patient = ? AND session_id = ?",
        {std::string(code), std::string(id)});
    if (v.empty()) return std::nullopt;
    return v.front();
  }
  std::vector<SessionSummary> sync_marks() override {
    std::lock_guard lock(m_);
    std::vector<SessionSummary> out;
    for (const auto& r : c_->query(
             "SELECT patient, session_id, t_last_sample_ns, status, has_metrics, store_key FROM sessions")) {
      SessionSummary s;
      s.patient = as_text(r[0]);
      s.session_id = as_text(r[1]);
      s.t_last_sample_ns = as_i64(r[2]);
      s.status = as_text(r[3]);
      s.has_metrics = as_i64(r[4]) != 0;
      s.store_key = as_i64(r[5]);
      out.push_back(std::move(s));
    }
    return out;
  }
  std::int64_t count_sessions(std::string_view code, std::int64_t from_ns) override {
    std::lock_guard lock(m_);
    return as_i64(c_->query("SELECT count(*) FROM sessions WHERE patient = ? AND t_start_ns >= ?",
                            {std::string(code), from_ns})
                      .at(0)
                      .at(0));
  }

  std::int64_t add_note(const Note& n) override {
    std::lock_guard lock(m_);
    return as_i64(
        c_->query("INSERT INTO notes (patient, author, t_ns, text) VALUES (?, ?, ?, ?) RETURNING id",
                  {n.patient, n.author, n.t_ns, n.text})
            .at(0)
            .at(0));
  }
  std::vector<Note> notes(std::string_view code, std::size_t limit) override {
    std::lock_guard lock(m_);
    std::vector<Note> out;
    for (const auto& r : c_->query("SELECT id, patient, author, t_ns, text FROM notes WHERE patient = ? "
                                   "ORDER BY t_ns DESC, id DESC LIMIT ?",
                                   {std::string(code), static_cast<std::int64_t>(limit)}))
      out.push_back({as_i64(r[0]), as_text(r[1]), as_text(r[2]), as_i64(r[3]), as_text(r[4])});
    return out;
  }

  void add_web_session(const WebSession& w) override {
    run("INSERT INTO web_sessions (token_hash, account, csrf, created_ns, last_seen_ns, address) "
        "VALUES (?, ?, ?, ?, ?, ?)",
        {w.token_hash, w.account_id, w.csrf, w.created_ns, w.last_seen_ns, w.address});
  }
  std::optional<WebSession> web_session(std::string_view token_hash) override {
    std::lock_guard lock(m_);
    const auto r = c_->query(
        "SELECT token_hash, account, csrf, created_ns, last_seen_ns, address FROM "
        "web_sessions WHERE token_hash = ?",
        {std::string(token_hash)});
    if (r.empty()) return std::nullopt;
    return WebSession{as_text(r[0][0]), as_i64(r[0][1]), as_text(r[0][2]),
                      as_i64(r[0][3]),  as_i64(r[0][4]), as_text(r[0][5])};
  }
  void touch_web_session(std::string_view token_hash, std::int64_t now_ns) override {
    run("UPDATE web_sessions SET last_seen_ns = ? WHERE token_hash = ?", {now_ns, std::string(token_hash)});
  }
  void delete_web_session(std::string_view token_hash) override {
    run("DELETE FROM web_sessions WHERE token_hash = ?", {std::string(token_hash)});
  }
  void delete_web_sessions_of(std::int64_t account_id) override {
    run("DELETE FROM web_sessions WHERE account = ?", {account_id});
  }
  void purge_web_sessions(std::int64_t idle_before_ns, std::int64_t created_before_ns) override {
    run("DELETE FROM web_sessions WHERE last_seen_ns < ? OR created_ns < ?",
        {idle_before_ns, created_before_ns});
  }

  std::int64_t append_audit(const AuditEvent& e) override;
  std::vector<AuditRow> audit_rows(std::int64_t after_id, std::size_t limit) override;

 private:
  static constexpr const char* kPatientSelect =
      "SELECT code, created_ns, sessions_per_week, flexion_drop_deg, poor_data_fraction, no_data_hours FROM "
      "patients";

  void run(const std::string& sql, const std::vector<Value>& params) {
    std::lock_guard lock(m_);
    c_->query(sql, params);
  }
  std::optional<Account> one_account(const std::string& sql, const Value& key) {
    std::lock_guard lock(m_);
    const auto r = c_->query(sql, {key});
    if (r.empty()) return std::nullopt;
    return read_account(r[0]);
  }
  std::vector<SessionSummary> session_query(const std::string& sql, const std::vector<Value>& params) {
    std::lock_guard lock(m_);
    std::vector<SessionSummary> out;
    for (const auto& r : c_->query(sql, params)) out.push_back(read_session(r));
    return out;
  }

  std::mutex m_;
  std::unique_ptr<SqlConnection> c_;
};

void SqlIndex::upsert_session(const SessionSummary& s) {
  const std::string set =
      "store_key = excluded.store_key, t_start_ns = excluded.t_start_ns, t_end_ns = excluded.t_end_ns, "
      "status = excluded.status, pattern = excluded.pattern, t_last_sample_ns = excluded.t_last_sample_ns, "
      "has_metrics = excluded.has_metrics, track = excluded.track, duration_s = excluded.duration_s, "
      "elbow_rom_deg = excluded.elbow_rom_deg, elbow_max_deg = excluded.elbow_max_deg, "
      "shoulder_range_deg = excluded.shoulder_range_deg, shoulder_max_deg = excluded.shoulder_max_deg, "
      "sparc = excluded.sparc, ldlj = excluded.ldlj, fraction_vision = excluded.fraction_vision, "
      "fraction_occluded = excluded.fraction_occluded, fraction_inertial = excluded.fraction_inertial, "
      "repetitions = excluded.repetitions, wrist_path_m = excluded.wrist_path_m, "
      "peak_speed_mps = excluded.peak_speed_mps";
  run(std::string("INSERT INTO sessions (") + kSessionColumns +
          ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
          "ON CONFLICT (patient, session_id) DO UPDATE SET " +
          set,
      {s.patient,
       s.session_id,
       s.store_key,
       s.t_start_ns,
       s.t_end_ns,
       s.status,
       s.pattern,
       s.t_last_sample_ns,
       std::int64_t{s.has_metrics},
       s.track,
       s.duration_s,
       s.elbow_rom_deg,
       s.elbow_max_deg,
       s.shoulder_range_deg,
       s.shoulder_max_deg,
       s.sparc,
       s.ldlj,
       s.fraction_vision,
       s.fraction_occluded,
       s.fraction_inertial,
       std::int64_t{s.repetitions},
       s.wrist_path_m,
       s.peak_speed_mps});
}

std::int64_t SqlIndex::append_audit(const AuditEvent& e) {
  std::lock_guard lock(m_);
  std::int64_t id = 0;
  c_->transaction([&] {
    // One appender at a time across processes: SQLite's BEGIN IMMEDIATE holds the write lock;
    // PostgreSQL takes a transaction-scoped advisory lock.
    if (c_->dialect() == Dialect::kPostgres) c_->query("SELECT pg_advisory_xact_lock(1095914065)");
    const auto last = c_->query("SELECT id, hash FROM audit ORDER BY id DESC LIMIT 1");
    id = last.empty() ? 1 : as_i64(last[0][0]) + 1;
    const std::string prev = last.empty() ? kAuditGenesis : as_text(last[0][1]);
    const std::string t_utc = utc_text(e.t_ns);
    c_->query(
        "INSERT INTO audit (id, t_ns, t_utc, user_name, patient, session, action, result, address, "
        "prev_hash, hash) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        {id, e.t_ns, t_utc, e.user, e.patient, e.session, e.action, e.result, e.address, prev,
         audit_hash(prev, id, t_utc, e)});
  });
  return id;
}

std::vector<AuditRow> SqlIndex::audit_rows(std::int64_t after_id, std::size_t limit) {
  std::lock_guard lock(m_);
  std::vector<AuditRow> out;
  for (const auto& r :
       c_->query("SELECT id, t_ns, t_utc, user_name, patient, session, action, result, address, "
                 "prev_hash, hash FROM audit WHERE id > ? ORDER BY id LIMIT ?",
                 {after_id, static_cast<std::int64_t>(limit)})) {
    AuditRow a;
    a.id = as_i64(r[0]);
    a.event = {as_i64(r[1]),  as_text(r[3]), as_text(r[4]), as_text(r[5]),
               as_text(r[6]), as_text(r[7]), as_text(r[8])};
    a.t_utc = as_text(r[2]);
    a.prev_hash = as_text(r[9]);
    a.hash = as_text(r[10]);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

std::unique_ptr<Index> make_sql_index(std::unique_ptr<SqlConnection> connection) {
  return std::make_unique<SqlIndex>(std::move(connection));
}

}  // namespace armtrack::portal::detail
