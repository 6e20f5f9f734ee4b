#pragma once
// Internal: small RAII helpers over the SQLite C API, every failure a StoreError naming the file.
#include <sqlite3.h>
#include <armtrack/store/database.hpp>

#include <cstdint>
#include <string>

namespace armtrack::store::detail {

/// Throws StoreError "FILE: WHAT: sqlite message (code)" when rc is not one of the ok codes.
void check(sqlite3* db, int rc, const char* what);
std::string db_file(sqlite3* db);

/// One prepared statement; finalised by the destructor.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, double v);
  Statement& bind(int i, const std::string& v);
  Statement& bind_null(int i);
  /// True when a row is available, false when done; throws on error.
  bool step();
  /// Runs a statement that returns no rows, then resets it for the next bindings.
  void run();
  void reset();

  std::int64_t i64(int col) const { return sqlite3_column_int64(stmt_, col); }
  double f64(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string text(int col) const;
  bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  /// The prepared statement, for generic column access (replication).
  sqlite3_stmt* get() const { return stmt_; }
  /// Columns of the result (a file of an older schema opened read-only may have fewer).
  int columns() const { return sqlite3_column_count(stmt_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  const char* sql_;
};

/// A transaction that rolls back unless commit() was called.
class Transaction {
 public:
  explicit Transaction(sqlite3* db, bool immediate = true);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  sqlite3* db_;
  bool done_ = false;
};

void exec(sqlite3* db, const char* sql);
std::int64_t query_int(sqlite3* db, const char* sql);

}  // namespace armtrack::store::detail
