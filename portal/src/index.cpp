// Opening the index, and the audit chain (hash and verification), shared by both databases.
#include <armtrack/portal/crypto.hpp>
#include <armtrack/portal/index.hpp>
#include <nlohmann/json.hpp>

#include <ctime>
#include <string_view>

#include "sql_connection.hpp"

namespace armtrack::portal {

const char* to_string(Role role) { return role == Role::kAdmin ? "admin" : "clinician"; }

std::optional<Role> parse_role(std::string_view text) {
  if (text == "admin") return Role::kAdmin;
  if (text == "clinician") return Role::kClinician;
  return std::nullopt;
}

bool valid_account_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
          c == '_' || c == '-'))
      return false;
  return true;
}

namespace {
// True when `location` opens with a libpq connection keyword and '=' ("host=/run/pg dbname=x"): a
// key=value string, even when a value is a directory (a socket's host) with slashes in it.
bool libpq_keywords(const std::string& location) {
  static constexpr std::string_view kKeywords[] = {"host",
                                                   "hostaddr",
                                                   "port",
                                                   "dbname",
                                                   "user",
                                                   "password",
                                                   "passfile",
                                                   "service",
                                                   "sslmode",
                                                   "options",
                                                   "sslrootcert",
                                                   "connect_timeout",
                                                   "application_name",
                                                   "target_session_attrs",
                                                   "sslcert",
                                                   "sslkey",
                                                   "gssencmode",
                                                   "channel_binding"};
  const auto start = location.find_first_not_of(" \t");
  if (start == std::string::npos) return false;
  const auto eq = location.find('=', start);
  if (eq == std::string::npos) return false;
  auto key = std::string_view(location).substr(start, eq - start);
  while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.remove_suffix(1);
  for (const auto k : kKeywords)
    if (key == k) return true;
  return false;
}
}  // namespace

std::unique_ptr<Index> open_index(const std::string& location) {
  const bool uri = location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0;
  const bool keywords = libpq_keywords(location);
  if (uri || keywords) return detail::make_sql_index(detail::open_postgres(location));
  const std::string path = location.rfind("sqlite:", 0) == 0 ? location.substr(7) : location;
  if (path.empty()) throw IndexError("the index location is empty: expected a file or a postgresql:// URI");
  return detail::make_sql_index(detail::open_sqlite(path));
}

std::string utc_text(std::int64_t t_ns) {
  const std::time_t s = static_cast<std::time_t>(t_ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[40];
  const auto n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(buf + n, sizeof buf - n, ".%03dZ", static_cast<int>((t_ns / 1'000'000) % 1000));
  return buf;
}

std::string audit_hash(const std::string& prev_hash, std::int64_t id, const std::string& t_utc,
                       const AuditEvent& e) {
  // A JSON array is an unambiguous encoding of the fields (no separator can be forged in a field).
  const nlohmann::json row = {id, e.t_ns, t_utc, e.user, e.patient, e.session, e.action, e.result, e.address};
  return sha256_hex(prev_hash + row.dump());
}

AuditCheck verify_audit(Index& index) {
  AuditCheck c;
  std::string prev = kAuditGenesis;
  std::int64_t expect_id = 1, after = 0;
  while (true) {
    const auto rows = index.audit_rows(after, 5000);
    if (rows.empty()) break;
    for (const auto& r : rows) {
      ++c.rows;
      const bool changed =
          audit_hash(r.prev_hash, r.id, r.t_utc, r.event) != r.hash || utc_text(r.event.t_ns) != r.t_utc;
      std::int64_t bad = r.id;
      std::string why;
      if (changed) {
        why = "row " + std::to_string(r.id) +
              " was changed after it was written (its hash does not match its fields)";
      } else if (r.id > expect_id) {
        bad = expect_id;
        why = "row(s) " + std::to_string(expect_id) + ".." + std::to_string(r.id - 1) + " were removed";
      } else if (r.id < expect_id) {
        why = "row " + std::to_string(r.id) + " appears twice or out of order";
      } else if (r.prev_hash != prev) {
        // The previous row's fields and hash were rewritten together: this row still holds the hash
        // the previous row had when it was written.
        bad = r.id - 1;
        why = "row " + std::to_string(r.id - 1) + " was changed and its hash recomputed (row " +
              std::to_string(r.id) + " still holds the original hash)";
      }
      if (!why.empty()) {
        c.ok = false;
        c.first_bad_id = bad;
        c.why = why;
        return c;
      }
      prev = r.hash;
      expect_id = r.id + 1;
      after = r.id;
    }
  }
  c.head_hash = prev;
  return c;
}

}  // namespace armtrack::portal
