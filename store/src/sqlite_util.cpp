#include "sqlite_util.hpp"

#include <cstring>
#include <string>

namespace armtrack::store::detail {

std::string db_file(sqlite3* db) {
  const char* f = db ? sqlite3_db_filename(db, "main") : nullptr;
  return f && *f ? f : "(database)";
}

void check(sqlite3* db, int rc, const char* what) {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE) return;
  std::string msg = db_file(db) + ": " + what + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
  msg += " (" + std::string(sqlite3_errstr(rc)) + ")";
  // The operating system's reason says more than "disk I/O error" (a read-only file system, ...).
  if (const int e = db ? sqlite3_system_errno(db) : 0; (rc & 0xff) == SQLITE_IOERR && e != 0)
    msg += std::string(": ") + std::strerror(e);
  if ((rc & 0xff) == SQLITE_FULL) msg += "; the disk is full - free space and retry";
  if ((rc & 0xff) == SQLITE_READONLY || (rc & 0xff) == SQLITE_CANTOPEN || (rc & 0xff) == SQLITE_PERM)
    msg += "; check that the file and its folder are writable";
  throw StoreError(msg);
}

Statement::Statement(sqlite3* db, const char* sql) : db_(db), sql_(sql) {
  check(db_, sqlite3_prepare_v2(db_, sql, -1, &stmt_, nullptr), "prepare");
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int i, std::int64_t v) {
  check(db_, sqlite3_bind_int64(stmt_, i, v), "bind");
  return *this;
}
Statement& Statement::bind(int i, double v) {
  check(db_, sqlite3_bind_double(stmt_, i, v), "bind");
  return *this;
}
Statement& Statement::bind(int i, const std::string& v) {
  check(db_, sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT), "bind");
  return *this;
}
Statement& Statement::bind_null(int i) {
  check(db_, sqlite3_bind_null(stmt_, i), "bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  sqlite3_reset(stmt_);
  check(db_, rc, sql_);
  return false;
}

void Statement::run() {
  step();
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  return p ? reinterpret_cast<const char*>(p) : "";
}

Transaction::Transaction(sqlite3* db, bool immediate) : db_(db) {
  exec(db_, immediate ? "BEGIN IMMEDIATE" : "BEGIN");
}

Transaction::~Transaction() {
  if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  exec(db_, "COMMIT");
  done_ = true;
}

void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  if (err) sqlite3_free(err);
  check(db, rc, sql);
}

std::int64_t query_int(sqlite3* db, const char* sql) {
  Statement s(db, sql);
  return s.step() ? s.i64(0) : 0;
}

}  // namespace armtrack::store::detail
