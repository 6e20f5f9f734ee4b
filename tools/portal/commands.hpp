#pragma once
// The subcommands of `armtrack portal`: serve (the default), user ..., audit ...
#include <filesystem>
#include <string>

namespace armtrack::portal_tool {

/// Where the portal keeps its own files: $XDG_DATA_HOME/armtrack/portal (~/.local/share/...).
std::filesystem::path default_state_dir();

struct Common {
  std::string index;      ///< --index: a file (SQLite) or postgresql://... ("" = STATE/index.db)
  std::string state_dir;  ///< --state-dir ("" = default_state_dir())
  std::filesystem::path state() const {
    return state_dir.empty() ? default_state_dir() : std::filesystem::path(state_dir);
  }
  std::string index_location() const { return index.empty() ? (state() / "index.db").string() : index; }
};

struct ServeArgs {
  Common common;
  std::string db;  ///< the recorder's store ("" = the per-user default)
  std::string address = "127.0.0.1";
  int port = 8443;
  std::string cert, key;  ///< "" = the self-signed demo certificate (loopback only)
  std::string assets;     ///< "" = share/armtrack/portal beside bin/
  std::string public_origin;
  bool live = true;    ///< subscribe to the DDS bus
  bool smooth = true;  ///< smoothed re-fusion of finished sessions for the figures
  int workers = 4;
  double sync_interval = 5.0;
  double live_stream_max = 3600;  ///< s an event stream lasts before the browser reconnects (re-authorized)
  std::string port_file;          ///< write the bound port here (tests use --port 0)
};

int serve(const ServeArgs& args);

struct UserArgs {
  Common common;
  std::string action;  ///< add, passwd, disable, enable, assign, unassign, list
  std::string name;
  std::string patient;
  std::string role = "clinician";
  bool password_stdin = false;
};

int user(const UserArgs& args);

struct AuditArgs {
  Common common;
  std::string action;  ///< verify, show
  int last = 50;
};

int audit(const AuditArgs& args);

}  // namespace armtrack::portal_tool
