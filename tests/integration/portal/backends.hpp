#pragma once
// Runs a test against both index databases: SQLite in a temporary file and PostgreSQL on a server
// the test starts (one per test process, stopped at its end).
#include <gtest/gtest.h>

#include <memory>

#include "fixtures.hpp"
#include "pg_server.hpp"

namespace armtrack::portal::testing {

inline PgServer& pg_server() {
  static PgServer server;
  return server;
}

class Backends : public ::testing::TestWithParam<std::string> {
 protected:
  /// A fresh index location of the test's backend; GTEST_SKIP()s without a PostgreSQL server.
  std::string location() {
    if (GetParam() == "sqlite") return (dir_.path / "index.db").string();
    if (!pg_server().skip_reason().empty()) return "";
    return pg_server().fresh_database();
  }
  bool skipped() { return GetParam() == "postgresql" && !pg_server().skip_reason().empty(); }
  store::testing::TempDir dir_;
};

#define ARMTRACK_SKIP_WITHOUT_SERVER()                        \
  do {                                                        \
    if (skipped()) GTEST_SKIP() << pg_server().skip_reason(); \
  } while (0)

inline std::string backend_name(const ::testing::TestParamInfo<std::string>& i) { return i.param; }

}  // namespace armtrack::portal::testing
