#pragma once
// The subcommands of `armtrack sessions`, each returning the process exit code.
#include <armtrack/store/database.hpp>

#include <string>

namespace armtrack::sessions_tool {

struct Args {
  std::string command;  ///< list, info, export, report, delete, refuse
  std::string id;       ///< session key or session id
  std::string db;       ///< --db FILE ("" = the per-user default)
  std::string format;   ///< export --format
  std::string out;      ///< -o PATH
  std::string json;     ///< report --json FILE
  std::string track;    ///< --track NAME ("" = newest)
  std::string method;   ///< refuse --method
  bool smooth = false;  ///< refuse --smooth
  bool yes = false;     ///< delete without asking (--yes)
  std::string patient;  ///< import --patient CODE
  std::string pattern;  ///< import --pattern NAME
};

int cmd_list(store::Database& db);
int cmd_info(store::Database& db, const Args& a);
/// `damaged`: the store failed its integrity check; export what can be read (store::salvage_session).
int cmd_export(store::Database& db, const Args& a, bool damaged = false);
int cmd_report(store::Database& db, const Args& a);
int cmd_delete(store::Database& db, const Args& a);
int cmd_refuse(store::Database& db, const Args& a);
int cmd_import(const std::filesystem::path& db_path, const Args& a);

}  // namespace armtrack::sessions_tool
