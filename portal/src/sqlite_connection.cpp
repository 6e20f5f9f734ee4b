// The index's SQLite connection: one file in WAL mode, its own application_id ('ARMP') so that it is
// never mistaken for the session store, busy timeout for a second portal process on the same file.
#include <sqlite3.h>

#include <cmath>
#include <filesystem>

#include "sql_connection.hpp"

namespace armtrack::portal::detail {

namespace {

constexpr int kApplicationId = 0x41524D50;  // 'ARMP'

class SqliteConnection final : public SqlConnection {
 public:
  explicit SqliteConnection(const std::string& path) : path_(path) {
    std::error_code ec;
    const auto dir = std::filesystem::path(path).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    if (sqlite3_open_v2(path.c_str(), &db_,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw IndexError("cannot open the portal index " + path + ": " + why);
    }
    sqlite3_busy_timeout(db_, 5000);
    const auto app = query("PRAGMA application_id", {});
    const auto tables = query("SELECT count(*) FROM sqlite_master", {});
    const std::int64_t id = app.empty() ? 0 : as_i64(app[0][0]);
    if (id != kApplicationId && !(id == 0 && as_i64(tables[0][0]) == 0)) {
      sqlite3_close(db_);
      throw IndexError("the file " + path +
                       " is not an armtrack portal index (its SQLite application_id is " +
                       std::to_string(id) + "); give --index another file");
    }
    script(
        "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON; PRAGMA application_id=" +
        std::to_string(kApplicationId) + ";");
  }
  ~SqliteConnection() override { sqlite3_close(db_); }

  Dialect dialect() const override { return Dialect::kSqlite; }
  std::string describe() const override { return "SQLite " + path_; }

  std::vector<Row> query(const std::string& sql, const std::vector<Value>& params) override {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &st, nullptr) != SQLITE_OK)
      fail("prepare", sql);
    for (std::size_t i = 0; i < params.size(); ++i) bind(st, static_cast<int>(i + 1), params[i]);
    std::vector<Row> rows;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      Row r;
      for (int c = 0; c < sqlite3_column_count(st); ++c) r.push_back(column(st, c));
      rows.push_back(std::move(r));
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) fail("step", sql);
    return rows;
  }

  void script(const std::string& sql) override {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string why = err ? err : "?";
      sqlite3_free(err);
      throw IndexError(path_ + ": " + why);
    }
  }

  void transaction(const std::function<void()>& body) override {
    script("BEGIN IMMEDIATE");
    try {
      body();
      script("COMMIT");
    } catch (...) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

 private:
  [[noreturn]] void fail(const char* what, const std::string& sql) {
    throw IndexError(path_ + ": " + what + " failed: " + sqlite3_errmsg(db_) + " (in: " + sql.substr(0, 80) +
                     ")");
  }
  static void bind(sqlite3_stmt* st, int i, const Value& v) {
    if (std::holds_alternative<std::int64_t>(v))
      sqlite3_bind_int64(st, i, std::get<std::int64_t>(v));
    else if (std::holds_alternative<double>(v))
      sqlite3_bind_double(st, i, std::get<double>(v));
    else if (std::holds_alternative<std::string>(v)) {
      const auto& s = std::get<std::string>(v);
      sqlite3_bind_text(st, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    } else
      sqlite3_bind_null(st, i);
  }
  static Value column(sqlite3_stmt* st, int c) {
    switch (sqlite3_column_type(st, c)) {
      case SQLITE_INTEGER:
        return sqlite3_column_int64(st, c);
      case SQLITE_FLOAT:
        return sqlite3_column_double(st, c);
      case SQLITE_NULL:
        return nullptr;
      default: {
        const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(st, c));
        return std::string(p ? p : "", static_cast<std::size_t>(sqlite3_column_bytes(st, c)));
      }
    }
  }

  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace

std::int64_t as_i64(const Value& v) {
  if (std::holds_alternative<std::int64_t>(v)) return std::get<std::int64_t>(v);
  if (std::holds_alternative<double>(v)) return static_cast<std::int64_t>(std::get<double>(v));
  if (std::holds_alternative<std::string>(v)) {
    const auto& s = std::get<std::string>(v);
    if (s == "t") return 1;  // PostgreSQL booleans
    if (s == "f") return 0;
    return s.empty() ? 0 : std::stoll(s);
  }
  return 0;
}

double as_f64(const Value& v) {
  if (std::holds_alternative<double>(v)) return std::get<double>(v);
  if (std::holds_alternative<std::int64_t>(v)) return static_cast<double>(std::get<std::int64_t>(v));
  if (std::holds_alternative<std::string>(v)) {
    const auto& s = std::get<std::string>(v);
    return s.empty() || s == "NaN" ? std::nan("") : std::stod(s);
  }
  return std::nan("");
}

std::string as_text(const Value& v) {
  if (std::holds_alternative<std::string>(v)) return std::get<std::string>(v);
  if (std::holds_alternative<std::int64_t>(v)) return std::to_string(std::get<std::int64_t>(v));
  if (std::holds_alternative<double>(v)) return std::to_string(std::get<double>(v));
  return "";
}

std::unique_ptr<SqlConnection> open_sqlite(const std::string& path) {
  return std::make_unique<SqliteConnection>(path);
}

}  // namespace armtrack::portal::detail
