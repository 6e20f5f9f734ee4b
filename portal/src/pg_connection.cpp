// The index's PostgreSQL connection (libpqxx 6.4 over libpq): for a hospital that runs more than one
// portal process, or wants its database server's backups and replication. Parameters travel as
// text and the server infers their types from the statement.
#include <pqxx/pqxx>

#include <cmath>
#include <cstdio>
#include <memory>

#include "sql_connection.hpp"

namespace armtrack::portal::detail {

namespace {

/// '?' placeholders -> $1, $2, ... (the index's SQL has no '?' inside literals).
std::string numbered(const std::string& sql) {
  std::string out;
  int n = 0;
  for (char c : sql) {
    if (c == '?') {
      out += '$';
      out += std::to_string(++n);
    } else {
      out += c;
    }
  }
  return out;
}

std::string text_of(const Value& v) {
  if (std::holds_alternative<double>(v)) {
    const double d = std::get<double>(v);
    if (std::isnan(d)) return "NaN";
    if (std::isinf(d)) return d > 0 ? "Infinity" : "-Infinity";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    return buf;
  }
  return as_text(v);
}

class PgConnection final : public SqlConnection {
 public:
  explicit PgConnection(const std::string& conninfo) : conninfo_(conninfo) {
    try {
      conn_ = std::make_unique<pqxx::connection>(conninfo);
    } catch (const std::exception& e) {
      throw IndexError("cannot connect to the PostgreSQL index (" + redacted() + "): " + e.what());
    }
  }

  Dialect dialect() const override { return Dialect::kPostgres; }
  std::string describe() const override { return "PostgreSQL " + redacted(); }

  std::vector<Row> query(const std::string& sql, const std::vector<Value>& params) override {
    try {
      if (txn_) return run(*txn_, sql, params);
      pqxx::work w(*conn_);
      auto rows = run(w, sql, params);
      w.commit();
      return rows;
    } catch (const pqxx::sql_error& e) {
      throw IndexError(describe() + ": " + e.what() + " (in: " + sql.substr(0, 80) + ")");
    } catch (const pqxx::broken_connection& e) {
      throw IndexError(describe() + ": the connection to the server was lost: " + e.what());
    }
  }

  void script(const std::string& sql) override {
    try {
      pqxx::work w(*conn_);
      w.exec(sql);
      w.commit();
    } catch (const std::exception& e) {
      throw IndexError(describe() + ": " + e.what());
    }
  }

  void transaction(const std::function<void()>& body) override {
    try {
      txn_ = std::make_unique<pqxx::work>(*conn_);
      body();
      txn_->commit();
      txn_.reset();
    } catch (...) {
      txn_.reset();  // aborts
      throw;
    }
  }

 private:
  static std::vector<Row> run(pqxx::transaction_base& t, const std::string& sql,
                              const std::vector<Value>& params) {
    std::vector<std::string> texts;
    texts.reserve(params.size());
    for (const auto& p : params) texts.push_back(text_of(p));
    const pqxx::result r = t.exec_params(numbered(sql), pqxx::prepare::make_dynamic_params(texts));
    std::vector<Row> rows;
    rows.reserve(r.size());
    for (const auto& row : r) {
      Row out;
      out.reserve(row.size());
      for (const auto& f : row) {
        if (f.is_null())
          out.emplace_back(nullptr);
        else
          out.emplace_back(std::string(f.c_str(), f.size()));
      }
      rows.push_back(std::move(out));
    }
    return rows;
  }

  /// The connection string without a password, for messages.
  std::string redacted() const {
    std::string s = conninfo_;
    const auto at = s.find('@');
    const auto scheme = s.find("://");
    if (scheme != std::string::npos && at != std::string::npos && at > scheme) {
      const auto colon = s.find(':', scheme + 3);
      if (colon != std::string::npos && colon < at) s.replace(colon + 1, at - colon - 1, "***");
    }
    const auto pw = s.find("password=");
    if (pw != std::string::npos) {
      const auto end = s.find(' ', pw);
      s.replace(pw + 9, (end == std::string::npos ? s.size() : end) - pw - 9, "***");
    }
    return s;
  }

  std::string conninfo_;
  std::unique_ptr<pqxx::connection> conn_;
  std::unique_ptr<pqxx::work> txn_;
};

}  // namespace

std::unique_ptr<SqlConnection> open_postgres(const std::string& conninfo) {
  return std::make_unique<PgConnection>(conninfo);
}

}  // namespace armtrack::portal::detail
