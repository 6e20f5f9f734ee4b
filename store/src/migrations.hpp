#pragma once
// Internal: bringing a store written by an older armtrack to kSchemaVersion, one step per version,
// each in its own transaction (a failed step leaves the file at the version before it).
#include <sqlite3.h>

#include <cstdint>

namespace armtrack::store::detail {

/// Schema 1 -> 2: the home-to-hospital link's bookkeeping tables (link_inbound, link_sessions,
/// link_outbound). Rows already stored are not touched.
void migrate_1_to_2(sqlite3* db);
/// Runs every step from `version` up to kSchemaVersion.
void migrate(sqlite3* db, std::int64_t version);

}  // namespace armtrack::store::detail
