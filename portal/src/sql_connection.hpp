#pragma once
// Internal: the one thing SQLite and PostgreSQL differ in for the index: how a statement is sent
// and its rows read back. SQL is written with '?' placeholders; the PostgreSQL connection numbers
// them ($1, $2, ...). Values travel as int64, double, text or NULL.
#include <armtrack/portal/index.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

namespace armtrack::portal::detail {

using Value = std::variant<std::nullptr_t, std::int64_t, double, std::string>;
using Row = std::vector<Value>;

std::int64_t as_i64(const Value& v);
double as_f64(const Value& v);  ///< NULL (how SQLite stores NaN) reads as NaN
std::string as_text(const Value& v);

enum class Dialect { kSqlite, kPostgres };

class SqlConnection {
 public:
  virtual ~SqlConnection() = default;
  virtual Dialect dialect() const = 0;
  virtual std::string describe() const = 0;
  /// Runs one statement with parameters; its rows (none for statements without results).
  virtual std::vector<Row> query(const std::string& sql, const std::vector<Value>& params = {}) = 0;
  /// Runs several statements without parameters (schema).
  virtual void script(const std::string& sql) = 0;
  /// Runs `body` in one transaction that writes (SQLite: BEGIN IMMEDIATE); rolls back when it throws.
  virtual void transaction(const std::function<void()>& body) = 0;
};

std::unique_ptr<SqlConnection> open_sqlite(const std::string& path);
std::unique_ptr<SqlConnection> open_postgres(const std::string& conninfo);

/// The index over a connection (sql_index.cpp).
std::unique_ptr<Index> make_sql_index(std::unique_ptr<SqlConnection> connection);

}  // namespace armtrack::portal::detail
