#pragma once
// Internal: rows of any table as SQLite holds them (integer, real, text, null), their compact
// encoding for the link, and their checksum. Nothing here knows the armtrack tables: the copy is the
// same whatever columns a later schema adds.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

struct sqlite3_stmt;

namespace armtrack::store::detail {

/// One SQLite value, exactly: an integer is 64-bit, a real is the double SQLite returned.
struct Value {
  enum Type : std::uint8_t { kNull = 0, kInt = 1, kReal = 2, kText = 3 } type = kNull;
  std::int64_t i = 0;
  double f = 0.0;
  std::string text;
  bool operator==(const Value& o) const;
};

/// Rows of one table: named columns, one cursor per row (its rowid in the source table).
struct RowSet {
  std::vector<std::string> columns;
  std::vector<std::int64_t> cursors;
  std::vector<std::vector<Value>> rows;  ///< rows[r][c] is column c of row r
};

/// Reads column `col` of the current row of `s`.
Value column_value(sqlite3_stmt* s, int col);
/// Binds `v` to parameter `i` of `s` (1-based).
void bind_value(sqlite3_stmt* s, int i, const Value& v);

/// Column-major encoding: per column the values of every row (integers as zig-zag varint deltas from
/// the row before, reals XOR the row before, text said once when it repeats), then compressible.
/// Cursors are deltas from `after`.
std::vector<std::uint8_t> encode_rows(const RowSet& rows, std::int64_t after);
/// Throws StoreError naming what was malformed.
RowSet decode_rows(const std::uint8_t* data, std::size_t size, std::int64_t after);

/// The checksum of one row: 64-bit FNV-1a over its columns in the order of `order` (indices into
/// the row, chosen by the caller so that both sides hash the same columns in the same order: by
/// name). Independent of the encoding.
std::uint64_t row_hash(const std::vector<Value>& row, const std::vector<int>& order);
/// Indices of `columns` sorted by name.
std::vector<int> name_order(const std::vector<std::string>& columns);

/// Little helpers for the manifest's encoding.
void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v);
void put_text(std::vector<std::uint8_t>& out, const std::string& s);
/// A cursor over encoded bytes; every read throws StoreError("malformed ...") past the end.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  std::uint64_t varint();
  std::string text();
  std::uint8_t byte();
  std::uint64_t u64();  ///< 8 bytes little-endian
  const std::uint8_t* bytes(std::size_t n);
  bool done() const { return p_ == end_; }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v);

}  // namespace armtrack::store::detail
