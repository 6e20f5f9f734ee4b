// The access matrix, on both index databases: 3 clinicians x 4 patients x every patient route.
// 200 for an assigned patient, 404 for any other (as for one that does not exist), 401 without a
// sign-in. The list route: 200, and the patient is on it exactly when assigned.
#include <sqlite3.h>
#include <pqxx/pqxx>

#include "app_fixture.hpp"
#include "backends.hpp"

namespace armtrack::portal::testing {
namespace {

class PortalBackends : public Backends {};

const std::vector<std::string> kPatients = {"P1", "P2", "P3", "P4"};
const std::map<std::string, std::vector<std::string>> kAssigned = {
    {"c1", {"P1", "P2"}}, {"c2", {"P2", "P3"}}, {"c3", {"P4"}}};

std::vector<std::pair<std::string, std::string>> routes(const std::string& p, const std::string& s) {
  const auto base = "/patients/" + p;
  return {{"patient", base},
          {"session", base + "/sessions/" + s},
          {"live", base + "/live"},
          {"live", base + "/live/events"},
          {"replay", base + "/sessions/" + s + "/replay?from=0&to=2"},
          {"export", base + "/sessions/" + s + "/export/csv"},
          {"export", base + "/sessions/" + s + "/report.html"}};
}

TEST_P(PortalBackends, access_matrix) {
  ARMTRACK_SKIP_WITHOUT_SERVER();
  AppFixture f(location(), kPatients);
  for (const auto& [name, patients] : kAssigned) f.add_account(name, Role::kClinician, patients);
  std::map<std::string, std::string> session_of;
  for (const auto& p : kPatients) session_of[p] = f.index().sessions(p).at(0).session_id;
  int cells = 0;
  Client anonymous(f.app());
  for (const auto& [name, assigned] : kAssigned) {
    Client c(f.app());
    ASSERT_EQ(c.login(name).status, 303);
    const auto list = c.get("/patients");
    ASSERT_EQ(list.status, 200);
    for (const auto& p : kPatients) {
      const bool mine = std::find(assigned.begin(), assigned.end(), p) != assigned.end();
      EXPECT_EQ(list.body.find(">" + p + "</a>") != std::string::npos, mine) << name << " list " << p;
      ++cells;
      for (const auto& [route, url] : routes(p, session_of[p])) {
        EXPECT_EQ(c.get(url).status, mine ? 200 : 404) << name << " " << route << " " << url;
        EXPECT_EQ(anonymous.get(url).status, 401) << route << " " << url;
        ++cells;
      }
    }
  }
  EXPECT_EQ(anonymous.get("/patients").status, 401);
  EXPECT_EQ(cells, 3 * 4 * 8);
  // Every denial is in the audit log.
  int denials = 0;
  for (const auto& r : f.index().audit_rows(0, 100000)) denials += r.event.result.rfind("denied", 0) == 0;
  EXPECT_GE(denials, 3 * 7 * 2 + 3 * 4 * 7);
}

void raw_sql(const std::string& location, const std::string& sql) {
  if (location.find("host=") == 0) {
    pqxx::connection c(location);
    pqxx::nontransaction(c).exec(sql);
    return;
  }
  sqlite3* h = nullptr;
  sqlite3_open(location.c_str(), &h);
  char* err = nullptr;
  const int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &err);
  const std::string why = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(h);
  if (rc != SQLITE_OK) throw std::runtime_error(why);
}

TEST_P(PortalBackends, the_database_keeps_the_audit_log_append_only) {
  ARMTRACK_SKIP_WITHOUT_SERVER();
  const auto where = location();
  auto index = open_index(where);
  for (int i = 0; i < 3; ++i) index->append_audit({i + 1, "ann", "P1", "", "view", "ok", "::1"});
  EXPECT_THROW(raw_sql(where, "UPDATE audit SET result = 'denied' WHERE id = 2"), std::exception);
  EXPECT_THROW(raw_sql(where, "DELETE FROM audit WHERE id = 2"), std::exception);
  if (where.find("host=") == 0) {
    EXPECT_THROW(raw_sql(where, "TRUNCATE audit"), std::exception);
  }
  EXPECT_TRUE(verify_audit(*index).ok);
  EXPECT_EQ(verify_audit(*index).rows, 3);
}

INSTANTIATE_TEST_SUITE_P(Portal, PortalBackends, ::testing::Values("sqlite", "postgresql"), backend_name);

}  // namespace
}  // namespace armtrack::portal::testing
