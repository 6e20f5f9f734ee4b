// armtrack sessions list|info ID|export ID --format F -o PATH|report ID -o FILE [--json FILE]|
//                   delete ID|refuse ID [--method M] [--smooth]   [--db FILE]
#include <armtrack/store/database.hpp>
#include <armtrack/version.hpp>

#include <cstdio>
#include <cstring>
#include <optional>
#include <string_view>

#include "commands.hpp"

namespace {
using armtrack::sessions_tool::Args;

constexpr const char* kUsage =
    "usage: armtrack sessions COMMAND [ARGS] [--db FILE]\n"
    "  list                                   sessions: patient, date, duration, pattern, completeness\n"
    "  info ID                                topics, counts, rates, gaps, tracks\n"
    "  export ID --format F -o PATH [--track T]  F: folder | csv | trc | mot | c3d | mcap\n"
    "                                         (mcap: every stream and every track, for Foxglove)\n"
    "  report ID -o report.html [--json FILE] [--track T]  page for the physiotherapist (+ JSON);\n"
    "                                         without --track: a smoothed re-fusion, made on first use\n"
    "  delete ID [--yes]                      remove a session and all its samples\n"
    "  refuse ID [--method M] [--smooth]      fuse the raw streams again into a new track\n"
    "                                         M: deterministic | inertial | ekf | ekf-lm\n"
    "  import DIR [--patient P] [--pattern N] a session folder (imu.csv, ..., states.csv) as a session\n"
    "  import FILE.mcap                       a session exported as mcap, as it was\n"
    "ID is the number in the first column of 'list' or the session id.\n"
    "--db FILE: the store (default $XDG_DATA_HOME/armtrack/sessions.db, else\n"
    "           ~/.local/share/armtrack/sessions.db, created on first use)\n";

std::optional<Args> parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string_view s = argv[i];
    auto value = [&](std::string& into) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "armtrack sessions: %s needs a value\n", argv[i]);
        return false;
      }
      into = argv[++i];
      return true;
    };
    bool ok = true;
    if (s == "--db")
      ok = value(a.db);
    else if (s == "--format")
      ok = value(a.format);
    else if (s == "-o" || s == "--output")
      ok = value(a.out);
    else if (s == "--json")
      ok = value(a.json);
    else if (s == "--track")
      ok = value(a.track);
    else if (s == "--method")
      ok = value(a.method);
    else if (s == "--patient")
      ok = value(a.patient);
    else if (s == "--pattern")
      ok = value(a.pattern);
    else if (s == "--smooth")
      a.smooth = true;
    else if (s == "--yes" || s == "-y")
      a.yes = true;
    else if (s.size() > 1 && s[0] == '-') {
      std::fprintf(stderr, "armtrack sessions: unknown option '%s'\n%s", argv[i], kUsage);
      return std::nullopt;
    } else if (a.command.empty())
      a.command = s;
    else if (a.id.empty())
      a.id = s;
    else {
      std::fprintf(stderr, "armtrack sessions: unexpected argument '%s'\n%s", argv[i], kUsage);
      return std::nullopt;
    }
    if (!ok) return std::nullopt;
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  namespace st = armtrack::sessions_tool;
  if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::printf("armtrack sessions %s\n%s", armtrack::kVersion, kUsage);
    return 0;
  }
  const auto args = parse(argc, argv);
  if (!args) return 2;
  static const char* kNeedsId[] = {"info", "export", "report", "delete", "refuse", "import"};
  bool known = args->command == "list";
  for (const char* c : kNeedsId) {
    if (args->command != c) continue;
    known = true;
    if (args->id.empty()) {
      std::fprintf(stderr, "armtrack sessions %s: expected a session ID\n%s", c, kUsage);
      return 2;
    }
  }
  if (!known) {
    std::fprintf(stderr, "armtrack sessions: expected a command, got '%s'\n%s", args->command.c_str(),
                 kUsage);
    return 2;
  }
  try {
    const auto path = args->db.empty() ? armtrack::store::default_db_path() : std::filesystem::path(args->db);
    if (args->command == "import") return st::cmd_import(path, *args);
    armtrack::store::OpenOptions opt;
    opt.create = args->db.empty();  // the per-user default is created on first use; --db must exist
    std::optional<armtrack::store::Database> opened;
    bool damaged = false;
    try {
      opened.emplace(path, opt);
    } catch (const armtrack::store::DamagedStoreError& e) {
      // Say so, then read what can be read: list, info and export still work on the rest.
      std::fprintf(stderr, "armtrack sessions: %s\n", e.what());
      if (args->command != "list" && args->command != "info" && args->command != "export") return 1;
      opened.emplace(path, armtrack::store::OpenOptions::watcher());
      damaged = true;
    }
    armtrack::store::Database& db = *opened;
    if (db.recovered_sessions() > 0)
      std::fprintf(stderr,
                   "armtrack sessions: %d session(s) left open by a recorder that stopped "
                   "were marked interrupted\n",
                   db.recovered_sessions());
    if (args->command == "list") return st::cmd_list(db);
    if (args->command == "info") return st::cmd_info(db, *args);
    if (args->command == "export") return st::cmd_export(db, *args, damaged);
    if (args->command == "report") return st::cmd_report(db, *args);
    if (args->command == "delete") return st::cmd_delete(db, *args);
    return st::cmd_refuse(db, *args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack sessions: %s\n", e.what());
    return 1;
  }
}
