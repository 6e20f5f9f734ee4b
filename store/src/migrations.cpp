#include "migrations.hpp"

#include <armtrack/store/database.hpp>

#include <string>

#include "schema.hpp"
#include "sqlite_util.hpp"

namespace armtrack::store::detail {

namespace {
void set_version(sqlite3* db, std::int64_t v) {
  exec(db, ("PRAGMA user_version=" + std::to_string(v)).c_str());
}
}  // namespace

void migrate_1_to_2(sqlite3* db) {
  Transaction tx(db);
  exec(db, kLinkSchemaSql);
  set_version(db, 2);
  tx.commit();
}

void migrate(sqlite3* db, std::int64_t version) {
  if (version < 2) migrate_1_to_2(db);
}

}  // namespace armtrack::store::detail
