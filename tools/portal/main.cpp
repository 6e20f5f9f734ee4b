// armtrack portal: the clinician portal (HTTPS), its accounts and its audit log.
//   armtrack portal [--db FILE] [--listen ADDR] [--port N] [--cert F --key F] ...   serve
//   armtrack portal user add|passwd|disable|enable|assign|unassign|list ...
//   armtrack portal audit verify|show
#include <CLI/CLI.hpp>
#include <armtrack/version.hpp>

#include "commands.hpp"

using namespace armtrack::portal_tool;

namespace {
void add_common(CLI::App& app, Common& c) {
  app.add_option("--index", c.index,
                 "the portal's index: a file (SQLite) or postgresql://... (default STATE/index.db)");
  app.add_option("--state-dir", c.state_dir,
                 "where the portal keeps its index, demo certificate and export cache "
                 "(default $XDG_DATA_HOME/armtrack/portal, else ~/.local/share/armtrack/portal)");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"armtrack portal " + std::string(armtrack::kVersion) +
               ": the clinician portal, a secure web front for the sessions, live and recorded"};
  app.name("armtrack portal");
  ServeArgs s;
  add_common(app, s.common);
  app.add_option("--db", s.db, "the recorder's session store (default: the per-user store)");
  app.add_option("--listen", s.address,
                 "IP address to listen on (anything but loopback needs --cert, --key and an admin)");
  app.add_option("--port", s.port, "HTTPS port (0 = any free port)")->check(CLI::Range(0, 65535));
  app.add_option("--cert", s.cert,
                 "PEM certificate chain (default on loopback: a self-signed demo certificate)");
  app.add_option("--key", s.key, "PEM private key of --cert");
  app.add_option("--assets", s.assets,
                 "the pages' scripts and styles (default share/armtrack/portal beside bin/)");
  app.add_option("--public-origin", s.public_origin,
                 "https://HOST:PORT as browsers see the portal (Origin check)");
  app.add_flag("!--no-live", s.live, "do not join the DDS bus (no live pages)");
  app.add_flag("!--no-smooth", s.smooth,
               "do not make smoothed re-fusions of finished sessions (figures from the live track)");
  app.add_option("--workers", s.workers, "request worker threads")->check(CLI::Range(1, 64));
  app.add_option("--sync-interval", s.sync_interval, "seconds between syncs of the index from the store");
  app.add_option(
         "--live-stream-max", s.live_stream_max,
         "seconds one live event stream lasts; the page then reconnects at once, is authorized again, "
         "and resumes where it was")
      ->check(CLI::Range(1.0, 86400.0));
  app.add_option("--port-file", s.port_file, "write the bound port to this file once listening");

  UserArgs u;
  auto* user_cmd =
      app.add_subcommand("user", "accounts: add, passwd, disable, enable, assign, unassign, list");
  add_common(*user_cmd, u.common);
  user_cmd->add_option("action", u.action, "add | passwd | disable | enable | assign | unassign | list")
      ->required()
      ->check(CLI::IsMember({"add", "passwd", "disable", "enable", "assign", "unassign", "list"}));
  user_cmd->add_option("name", u.name, "account name");
  user_cmd->add_option("patient", u.patient, "patient code (assign, unassign)");
  user_cmd->add_option("--role", u.role, "clinician | admin (add)")
      ->check(CLI::IsMember({"clinician", "admin"}));
  user_cmd->add_flag("--password-stdin", u.password_stdin,
                     "read the password from standard input (one line)");

  AuditArgs a;
  auto* audit_cmd =
      app.add_subcommand("audit", "the audit log: verify its hash chain, or show its last rows");
  add_common(*audit_cmd, a.common);
  audit_cmd->add_option("action", a.action, "verify | show")
      ->required()
      ->check(CLI::IsMember({"verify", "show"}));
  audit_cmd->add_option("--last", a.last, "rows to show");

  CLI11_PARSE(app, argc, argv);
  // --index and --state-dir may stand before or after the subcommand.
  for (Common* c : {&u.common, &a.common}) {
    if (c->index.empty()) c->index = s.common.index;
    if (c->state_dir.empty()) c->state_dir = s.common.state_dir;
  }
  if (*user_cmd) return user(u);
  if (*audit_cmd) return audit(a);
  return serve(s);
}
