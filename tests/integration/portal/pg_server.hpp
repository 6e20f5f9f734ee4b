#pragma once
// A real PostgreSQL server for a test, started by the test itself: initdb in a temporary folder as an
// unprivileged user (runuser -u postgres when the test runs as root), listening only on a unix
// socket in that folder (no TCP port), stopped and removed at the end. skip_reason() says why there
// is none (only when no server binary is installed).
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <pqxx/pqxx>
#include <random>
#include <string>

#include "common/process.hpp"

namespace armtrack::portal::testing {

class PgServer {
 public:
  PgServer() {
    namespace fs = std::filesystem;
    for (const char* root : {"/usr/lib/postgresql"}) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(root, ec))
        if (fs::exists(e.path() / "bin" / "initdb")) bin_ = e.path() / "bin";
    }
    if (bin_.empty()) {
      skip_ = "no PostgreSQL server binary (initdb) under /usr/lib/postgresql/*/bin: install postgresql";
      return;
    }
    char tmpl[] = "/tmp/armtrack-pg-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    std::string as;
    if (::geteuid() == 0) {
      const passwd* pw = ::getpwnam("postgres");
      if (!pw) pw = ::getpwnam("nobody");
      if (::chown(dir_.c_str(), pw->pw_uid, pw->pw_gid) != 0) {
        skip_ = "cannot hand " + dir_.string() + " to an unprivileged user";
        return;
      }
      as = "runuser -u " + std::string(pw->pw_name) + " -- ";
    }
    port_ = 20000 + static_cast<int>(std::random_device{}() % 20000);
    int rc = 0;
    const auto init =
        armtrack::testing::run_command(as + (bin_ / "initdb").string() + " -D " + (dir_ / "data").string() +
                                           " -U armtrack --auth=trust -E UTF8 --no-sync",
                                       &rc);
    if (rc != 0) throw std::runtime_error("initdb failed: " + init);
    const auto start = armtrack::testing::run_command(
        as + (bin_ / "pg_ctl").string() + " -D " + (dir_ / "data").string() + " -l " +
            (dir_ / "log").string() + " -w -t 60 -o \"-k " + dir_.string() + " -p " + std::to_string(port_) +
            " -c listen_addresses='' -c fsync=off -c full_page_writes=off\" start",
        &rc);
    if (rc != 0) throw std::runtime_error("the PostgreSQL server did not start: " + start);
    as_ = as;
    running_ = true;
  }
  ~PgServer() {
    if (running_)
      armtrack::testing::run_command(as_ + (bin_ / "pg_ctl").string() + " -D " + (dir_ / "data").string() +
                                     " -m immediate -w stop");
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }
  PgServer(const PgServer&) = delete;
  PgServer& operator=(const PgServer&) = delete;

  const std::string& skip_reason() const { return skip_; }
  /// A libpq connection string for a new, empty database of this server.
  std::string fresh_database() {
    const std::string name = "t" + std::to_string(++databases_);
    pqxx::connection c(conninfo("postgres"));
    pqxx::nontransaction(c).exec("CREATE DATABASE " + name);
    return conninfo(name);
  }
  std::string conninfo(const std::string& db) const {
    return "host=" + dir_.string() + " port=" + std::to_string(port_) + " user=armtrack dbname=" + db;
  }

 private:
  std::filesystem::path bin_, dir_;
  std::string skip_, as_;
  int port_ = 0;
  int databases_ = 0;
  bool running_ = false;
};

}  // namespace armtrack::portal::testing
