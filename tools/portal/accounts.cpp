// armtrack portal user ... and armtrack portal audit ...: accounts and the audit log, on the command
// line of the portal's machine (where a new password is typed by the person who will use it).
#include <termios.h>
#include <unistd.h>
#include <armtrack/dds/clock.hpp>
#include <armtrack/portal/index.hpp>
#include <armtrack/portal/password.hpp>
#include <armtrack/qos/profiles.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"

namespace armtrack::portal_tool {
using namespace armtrack::portal;

std::filesystem::path default_state_dir() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg && *xdg && std::filesystem::path(xdg).is_absolute())
    return std::filesystem::path(xdg) / "armtrack" / "portal";
  const char* home = std::getenv("HOME");
  return std::filesystem::path(home && *home ? home : ".") / ".local" / "share" / "armtrack" / "portal";
}

namespace {

std::string read_line_hidden(const char* prompt) {
  std::fprintf(stderr, "%s", prompt);
  termios old{};
  const bool tty = isatty(STDIN_FILENO) && tcgetattr(STDIN_FILENO, &old) == 0;
  if (tty) {
    termios quiet = old;
    quiet.c_lflag &= ~static_cast<tcflag_t>(ECHO);
    tcsetattr(STDIN_FILENO, TCSANOW, &quiet);
  }
  std::string line;
  std::getline(std::cin, line);
  if (tty) {
    tcsetattr(STDIN_FILENO, TCSANOW, &old);
    std::fprintf(stderr, "\n");
  }
  return line;
}

/// A new password: typed twice at a terminal, or one line of stdin; checked against the policy.
std::optional<std::string> new_password(const UserArgs& a) {
  std::string pw = a.password_stdin ? read_line_hidden("") : read_line_hidden("new password: ");
  if (!a.password_stdin && read_line_hidden("the same again: ") != pw) {
    std::fprintf(stderr, "armtrack portal user: the two passwords are not the same; nothing changed\n");
    return std::nullopt;
  }
  if (const auto why = check_password(pw, a.name); !why.empty()) {
    std::fprintf(stderr, "armtrack portal user: %s; nothing changed\n", why.c_str());
    return std::nullopt;
  }
  return pw;
}

int list(Index& index) {
  std::printf("%-24s %-10s %-9s %s\n", "ACCOUNT", "ROLE", "STATE", "PATIENTS");
  for (const auto& a : index.accounts()) {
    std::string patients;
    for (const auto& p : index.assigned(a.id)) patients += (patients.empty() ? "" : ",") + p;
    std::printf("%-24s %-10s %-9s %s\n", a.name.c_str(), to_string(a.role),
                a.disabled ? "disabled" : "active", patients.empty() ? "-" : patients.c_str());
  }
  return 0;
}

int needs(const UserArgs& a, bool patient) {
  if (a.name.empty() || (patient && a.patient.empty())) {
    std::fprintf(stderr, "armtrack portal user %s: expected NAME%s\n", a.action.c_str(),
                 patient ? " PATIENT" : "");
    return 2;
  }
  if (patient && !qos::valid_patient_code(a.patient)) {
    std::fprintf(stderr, "armtrack portal user: '%s' is not a patient code (1 to 64 of A-Z a-z 0-9 _ -)\n",
                 a.patient.c_str());
    return 2;
  }
  return 0;
}

}  // namespace

int user(const UserArgs& a) {
  try {
    auto index = open_index(a.common.index_location());
    if (a.action == "list") return list(*index);
    if (const int rc = needs(a, a.action == "assign" || a.action == "unassign")) return rc;
    if (a.action == "add") {
      if (!valid_account_name(a.name)) {
        std::fprintf(stderr,
                     "armtrack portal user add: '%s' is not an account name (1 to 64 of A-Z a-z 0-9 . _ -)\n",
                     a.name.c_str());
        return 2;
      }
      if (index->account(a.name)) {
        std::fprintf(stderr, "armtrack portal user add: there is already an account named '%s'\n",
                     a.name.c_str());
        return 1;
      }
      const auto pw = new_password(a);
      if (!pw) return 1;
      Account acc{0, a.name, *parse_role(a.role), hash_password(*pw), false, dds::now_ns(), dds::now_ns()};
      index->add_account(acc);
      index->append_audit(
          {dds::now_ns(), a.name, "", "", "account add (" + a.role + ")", "ok", "command line"});
      std::printf("added %s account '%s' to %s\n", a.role.c_str(), a.name.c_str(), index->describe().c_str());
      return 0;
    }
    const auto acc = index->account(a.name);
    if (!acc) {
      std::fprintf(
          stderr,
          "armtrack portal user %s: there is no account named '%s' (see 'armtrack portal user list')\n",
          a.action.c_str(), a.name.c_str());
      return 1;
    }
    if (a.action == "passwd") {
      const auto pw = new_password(a);
      if (!pw) return 1;
      index->set_password(acc->id, hash_password(*pw), dds::now_ns());
      index->delete_web_sessions_of(acc->id);
      std::printf("password of '%s' changed; its web sessions were ended\n", a.name.c_str());
    } else if (a.action == "disable" || a.action == "enable") {
      index->set_disabled(acc->id, a.action == "disable");
      if (a.action == "disable") index->delete_web_sessions_of(acc->id);
      std::printf("account '%s' %sd\n", a.name.c_str(), a.action.c_str());
    } else if (a.action == "assign") {
      index->ensure_patient(a.patient, dds::now_ns());
      index->assign(acc->id, a.patient);
      std::printf("patient %s assigned to '%s'\n", a.patient.c_str(), a.name.c_str());
    } else {
      index->unassign(acc->id, a.patient);
      std::printf("patient %s no longer assigned to '%s'\n", a.patient.c_str(), a.name.c_str());
    }
    index->append_audit({dds::now_ns(), a.name, a.patient, "", "account " + a.action, "ok", "command line"});
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack portal user: %s\n", e.what());
    return 1;
  }
}

int audit(const AuditArgs& a) {
  try {
    auto index = open_index(a.common.index_location());
    if (a.action == "verify") {
      const auto c = verify_audit(*index);
      if (!c.ok) {
        std::printf("audit log NOT intact: %s (%lld rows checked, in %s)\n", c.why.c_str(),
                    static_cast<long long>(c.rows), index->describe().c_str());
        return 1;
      }
      std::printf("audit log intact: %lld rows, head %s (keep the head to detect a cut tail later)\n",
                  static_cast<long long>(c.rows), c.head_hash.c_str());
      return 0;
    }
    std::vector<AuditRow> rows;
    for (std::int64_t after = 0;;) {
      const auto page = index->audit_rows(after, 5000);
      if (page.empty()) break;
      rows.insert(rows.end(), page.begin(), page.end());
      after = page.back().id;
      if (rows.size() > static_cast<std::size_t>(a.last)) rows.erase(rows.begin(), rows.end() - a.last);
    }
    std::printf("%-6s %-24s %-16s %-12s %-28s %-22s %-28s %s\n", "ID", "TIME (UTC)", "USER", "PATIENT",
                "SESSION", "ACTION", "RESULT", "ADDRESS");
    for (const auto& r : rows)
      std::printf("%-6lld %-24s %-16s %-12s %-28s %-22s %-28s %s\n", static_cast<long long>(r.id),
                  r.t_utc.c_str(), r.event.user.c_str(), r.event.patient.c_str(), r.event.session.c_str(),
                  r.event.action.c_str(), r.event.result.c_str(), r.event.address.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack portal audit: %s\n", e.what());
    return 1;
  }
}

}  // namespace armtrack::portal_tool
