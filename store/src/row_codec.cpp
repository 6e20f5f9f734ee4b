#include "row_codec.hpp"

#include <sqlite3.h>
#include <armtrack/store/database.hpp>

#include <algorithm>
#include <cstring>
#include <numeric>

namespace armtrack::store::detail {

namespace {

constexpr std::uint8_t kMagic[3] = {'A', 'R', 2};  // row set, encoding version 2
// A column whose values are all reals: their XOR deltas follow byte by byte (every row's byte 0, then
// every row's byte 1, ...), so that the slowly changing sign, exponent and top bytes of a sensor's
// values line up and compress (the byte shuffle of blosc and HDF5); otherwise a tag per value.
constexpr std::uint8_t kColumnReals = 0xF0, kColumnTagged = 0xF1;
// A column equal to an earlier one in every row (a symmetric covariance's mirrored entries): its index.
constexpr std::uint8_t kColumnSame = 0xF2;
// A text equal to the previous row's in the same column (node names, topics, status lines repeat).
constexpr std::uint8_t kTextSame = 4;
// Far more than any table has; a bound keeps a malformed count from allocating gigabytes.
constexpr std::uint64_t kMaxColumns = 256;
constexpr std::uint64_t kMaxRows = 1u << 20;

std::uint64_t zigzag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
std::int64_t unzigzag(std::uint64_t v) { return static_cast<std::int64_t>((v >> 1) ^ (~(v & 1) + 1)); }
std::uint64_t bits_of(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}
double double_of(std::uint64_t b) {
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}
[[noreturn]] void malformed(const std::string& what) { throw StoreError("malformed link rows: " + what); }

// 64-bit FNV-1a.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  void add_u64(std::uint64_t v) {
    std::uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    add(b, 8);
  }
};

void encode_value(std::vector<std::uint8_t>& out, const Value& v, Value& prev) {
  if (v.type == Value::kText && prev.type == Value::kText && v.text == prev.text) {
    out.push_back(kTextSame);
    return;
  }
  out.push_back(v.type);
  switch (v.type) {
    case Value::kInt:
      put_varint(out, zigzag(static_cast<std::int64_t>(static_cast<std::uint64_t>(v.i) -
                                                       static_cast<std::uint64_t>(prev.i))));
      prev.i = v.i;
      break;
    case Value::kReal:
      put_u64(out, bits_of(v.f) ^ bits_of(prev.f));
      prev.f = v.f;
      break;
    case Value::kText:
      put_text(out, v.text);
      break;
    case Value::kNull:
      break;
  }
  if (v.type == Value::kText) {
    prev.type = Value::kText;
    prev.text = v.text;
  } else if (prev.type == Value::kText) {
    prev.type = Value::kNull;  // a text run is broken; integers and reals keep their deltas
  }
}

Value decode_value(Reader& in, Value& prev) {
  Value v;
  const std::uint8_t tag = in.byte();
  if (tag == kTextSame) {
    if (prev.type != Value::kText) malformed("a repeated text without a text before it");
    v.type = Value::kText;
    v.text = prev.text;
    return v;
  }
  if (tag > Value::kText) malformed("unknown value tag " + std::to_string(tag));
  v.type = static_cast<Value::Type>(tag);
  if (v.type == Value::kInt) {
    v.i = static_cast<std::int64_t>(static_cast<std::uint64_t>(prev.i) +
                                    static_cast<std::uint64_t>(unzigzag(in.varint())));
    prev.i = v.i;
  } else if (v.type == Value::kReal) {
    v.f = double_of(in.u64() ^ bits_of(prev.f));
    prev.f = v.f;
  } else if (v.type == Value::kText) {
    v.text = in.text();
  }
  if (v.type == Value::kText) {
    prev.type = Value::kText;
    prev.text = v.text;
  } else if (prev.type == Value::kText) {
    prev.type = Value::kNull;
  }
  return v;
}

}  // namespace

bool Value::operator==(const Value& o) const {
  if (type != o.type) return false;
  switch (type) {
    case kInt:
      return i == o.i;
    case kReal:
      return bits_of(f) == bits_of(o.f);
    case kText:
      return text == o.text;
    case kNull:
      return true;
  }
  return false;
}

Value column_value(sqlite3_stmt* s, int col) {
  Value v;
  switch (sqlite3_column_type(s, col)) {
    case SQLITE_INTEGER:
      v.type = Value::kInt;
      v.i = sqlite3_column_int64(s, col);
      break;
    case SQLITE_FLOAT:
      v.type = Value::kReal;
      v.f = sqlite3_column_double(s, col);
      break;
    case SQLITE_TEXT:
    case SQLITE_BLOB: {  // armtrack stores no blobs; a blob would travel as its bytes in text
      v.type = Value::kText;
      const auto* p = static_cast<const char*>(sqlite3_column_blob(s, col));
      v.text.assign(p ? p : "", static_cast<std::size_t>(sqlite3_column_bytes(s, col)));
      break;
    }
    default:
      break;
  }
  return v;
}

void bind_value(sqlite3_stmt* s, int i, const Value& v) {
  switch (v.type) {
    case Value::kInt:
      sqlite3_bind_int64(s, i, v.i);
      break;
    case Value::kReal:
      sqlite3_bind_double(s, i, v.f);
      break;
    case Value::kText:
      sqlite3_bind_text(s, i, v.text.data(), static_cast<int>(v.text.size()), SQLITE_TRANSIENT);
      break;
    case Value::kNull:
      sqlite3_bind_null(s, i);
      break;
  }
}

std::vector<std::uint8_t> encode_rows(const RowSet& rows, std::int64_t after) {
  std::vector<std::uint8_t> out(kMagic, kMagic + 3);
  put_varint(out, rows.columns.size());
  for (const auto& c : rows.columns) put_text(out, c);
  put_varint(out, rows.rows.size());
  std::int64_t prev_cursor = after;
  for (std::int64_t c : rows.cursors) {
    put_varint(out, static_cast<std::uint64_t>(c - prev_cursor));
    prev_cursor = c;
  }
  for (std::size_t c = 0; c < rows.columns.size(); ++c) {
    std::size_t same = c;
    for (std::size_t e = 0; e < c && same == c && !rows.rows.empty(); ++e)
      if (std::all_of(rows.rows.begin(), rows.rows.end(), [&](const auto& r) { return r[c] == r[e]; }))
        same = e;
    if (same != c) {
      out.push_back(kColumnSame);
      put_varint(out, same);
      continue;
    }
    const bool reals = std::all_of(rows.rows.begin(), rows.rows.end(),
                                   [&](const auto& r) { return r[c].type == Value::kReal; });
    out.push_back(reals ? kColumnReals : kColumnTagged);
    if (reals) {
      std::vector<std::uint64_t> x(rows.rows.size());
      std::uint64_t prev = 0;
      for (std::size_t r = 0; r < x.size(); ++r) {
        const std::uint64_t b = bits_of(rows.rows[r][c].f);
        x[r] = b ^ prev;
        prev = b;
      }
      for (int byte = 0; byte < 8; ++byte)
        for (std::uint64_t v : x) out.push_back(static_cast<std::uint8_t>(v >> (8 * byte)));
      continue;
    }
    Value prev;
    for (const auto& row : rows.rows) encode_value(out, row[c], prev);
  }
  return out;
}

RowSet decode_rows(const std::uint8_t* data, std::size_t size, std::int64_t after) {
  Reader in(data, size);
  const std::uint8_t* m = in.bytes(3);
  if (std::memcmp(m, kMagic, 3) != 0) malformed("not an armtrack row set (or another encoding version)");
  RowSet rs;
  const std::uint64_t ncols = in.varint();
  if (ncols == 0 || ncols > kMaxColumns) malformed(std::to_string(ncols) + " columns");
  for (std::uint64_t c = 0; c < ncols; ++c) rs.columns.push_back(in.text());
  const std::uint64_t nrows = in.varint();
  if (nrows > kMaxRows) malformed(std::to_string(nrows) + " rows");
  std::int64_t cursor = after;
  for (std::uint64_t r = 0; r < nrows; ++r) {
    const std::uint64_t d = in.varint();
    if (d == 0) malformed("cursors not increasing");
    cursor += static_cast<std::int64_t>(d);
    rs.cursors.push_back(cursor);
  }
  rs.rows.assign(nrows, std::vector<Value>(ncols));
  for (std::uint64_t c = 0; c < ncols; ++c) {
    const std::uint8_t kind = in.byte();
    if (kind == kColumnSame) {
      const std::uint64_t e = in.varint();
      if (e >= c) malformed("a column the same as a later one");
      for (std::uint64_t r = 0; r < nrows; ++r) rs.rows[r][c] = rs.rows[r][e];
      continue;
    }
    if (kind == kColumnReals) {
      const std::uint8_t* p = in.bytes(static_cast<std::size_t>(nrows) * 8);
      std::uint64_t prev = 0;
      for (std::uint64_t r = 0; r < nrows; ++r) {
        std::uint64_t x = 0;
        for (int byte = 0; byte < 8; ++byte) x |= std::uint64_t{p[byte * nrows + r]} << (8 * byte);
        prev ^= x;
        rs.rows[r][c].type = Value::kReal;
        rs.rows[r][c].f = double_of(prev);
      }
      continue;
    }
    if (kind != kColumnTagged) malformed("unknown column kind " + std::to_string(kind));
    Value prev;
    for (std::uint64_t r = 0; r < nrows; ++r) rs.rows[r][c] = decode_value(in, prev);
  }
  if (!in.done()) malformed("bytes left after the last row");
  return rs;
}

std::uint64_t row_hash(const std::vector<Value>& row, const std::vector<int>& order) {
  Fnv f;
  for (int c : order) {
    const Value& v = row[static_cast<std::size_t>(c)];
    f.add(&v.type, 1);
    if (v.type == Value::kInt) f.add_u64(static_cast<std::uint64_t>(v.i));
    if (v.type == Value::kReal) f.add_u64(bits_of(v.f));
    if (v.type == Value::kText) {
      f.add_u64(v.text.size());
      f.add(v.text.data(), v.text.size());
    }
  }
  return f.h;
}

std::vector<int> name_order(const std::vector<std::string>& columns) {
  std::vector<int> order(columns.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return columns[static_cast<std::size_t>(a)] < columns[static_cast<std::size_t>(b)];
  });
  return order;
}

void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

void put_text(std::vector<std::uint8_t>& out, const std::string& s) {
  put_varint(out, s.size());
  out.insert(out.end(), s.begin(), s.end());
}

void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::uint64_t Reader::varint() {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    const std::uint8_t b = byte();
    v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if ((b & 0x80) == 0) return v;
  }
  malformed("a number longer than 64 bits");
}

std::uint8_t Reader::byte() {
  if (p_ == end_) malformed("it ends early");
  return *p_++;
}

const std::uint8_t* Reader::bytes(std::size_t n) {
  if (static_cast<std::size_t>(end_ - p_) < n) malformed("it ends early");
  const std::uint8_t* p = p_;
  p_ += n;
  return p;
}

std::string Reader::text() {
  const std::uint64_t n = varint();
  if (n > static_cast<std::uint64_t>(end_ - p_)) malformed("a text longer than what is left");
  const auto* p = bytes(static_cast<std::size_t>(n));
  return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
}

std::uint64_t Reader::u64() {
  const std::uint8_t* p = bytes(8);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace armtrack::store::detail
