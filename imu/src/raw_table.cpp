#include <armtrack/imu/raw_table.hpp>

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

namespace armtrack::imu {
namespace {

std::string where(const std::string& src, size_t line, size_t col) {
  return src + ":" + std::to_string(line) + ":" + std::to_string(col);
}

std::string slurp(const std::string& path) {
  // gzread reads plain files unchanged, so one path serves both.
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw TableError(path + ":1:1: expected a readable CSV file, got an open error");
  std::string data;
  char buf[1 << 16];
  int n = 0;
  while ((n = gzread(f, buf, sizeof buf)) > 0) data.append(buf, static_cast<size_t>(n));
  const bool bad = n < 0;
  gzclose(f);
  // Where it broke: the line the good part of the stream ended in.
  if (bad)
    throw TableError(where(path, static_cast<size_t>(std::count(data.begin(), data.end(), '\n')) + 1, 1) +
                     ": expected gzip or plain text, got a corrupt gzip stream");
  return data;
}

// A bad row: an error (strict reading) or a row left out and listed (lenient reading).
void reject(SkippedRow bad, bool skip_bad_rows, const std::string& src, std::vector<SkippedRow>& skipped) {
  if (!skip_bad_rows) throw TableError(where(src, bad.line, bad.column) + ": " + bad.what);
  skipped.push_back(std::move(bad));
}

}  // namespace

std::optional<size_t> RawTable::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return std::nullopt;
}

size_t RawTable::require(const std::string& name) const {
  if (auto i = find(name)) return *i;
  throw TableError(source + ":1:1: expected a column '" + name + "' in the header, got none");
}

RawTable read_table(const std::string& path, bool skip_bad_rows) {
  const std::string data = slurp(path);
  RawTable t;
  t.source = path;
  size_t pos = 0, line = 0;
  auto next_line = [&](std::string_view& out) {
    if (pos >= data.size()) return false;
    size_t e = data.find('\n', pos);
    if (e == std::string::npos) e = data.size();
    out = std::string_view(data).substr(pos, e - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = e + 1;
    ++line;
    return true;
  };
  std::string_view l;
  if (!next_line(l)) throw TableError(path + ":1:1: expected a header line, got an empty file");
  for (size_t b = 0;;) {
    const size_t e = l.find(',', b);
    std::string_view name = l.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
    while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
    while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
    t.names.emplace_back(name);
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  t.columns.resize(t.names.size());
  std::vector<double> row(t.names.size());
  while (next_line(l)) {
    if (l.empty()) continue;
    // The row is parsed whole first, so that a bad one adds nothing to any column.
    std::optional<SkippedRow> bad;
    std::vector<std::pair<size_t, std::string>> text;  // this row's non-numeric cells
    size_t b = 0;
    for (size_t c = 0; c < t.names.size() && !bad; ++c) {
      size_t e = l.find(',', b);
      if (e == std::string_view::npos) {
        if (c + 1 < t.names.size()) {
          bad = SkippedRow{
              line, c + 2,
              "expected " + std::to_string(t.names.size()) + " cells, got " + std::to_string(c + 1)};
          break;
        }
        e = l.size();
      }
      double v = std::numeric_limits<double>::quiet_NaN();
      if (e > b) {
        auto [p, ec] = std::from_chars(l.data() + b, l.data() + e, v);
        if (ec != std::errc() || p != l.data() + e) {
          v = std::numeric_limits<double>::quiet_NaN();
          text.emplace_back(c, std::string(l.substr(b, e - b)));
        }
      }
      row[c] = v;
      b = e + 1;
    }
    if (bad) {
      reject(std::move(*bad), skip_bad_rows, path, t.skipped);
      continue;
    }
    for (auto& [c, cell] : text) t.text_cells[{t.lines.size(), c}] = std::move(cell);
    for (size_t c = 0; c < t.names.size(); ++c) t.columns[c].push_back(row[c]);
    t.lines.push_back(line);
  }
  return t;
}

RawImu raw_imu_from_table(const RawTable& table, bool skip_bad_rows) {
  const char* need[] = {"t", "gx", "gy", "gz", "ax", "ay", "az"};
  size_t idx[7];
  for (int i = 0; i < 7; ++i) idx[i] = table.require(need[i]);
  const auto mx = table.find("mx"), my = table.find("my"), mz = table.find("mz");
  const bool has_mag = mx && my && mz;
  RawImu r;
  r.skipped = table.skipped;
  const size_t n = table.rows();
  r.t.reserve(n);
  r.gyr.reserve(n);
  r.acc.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const size_t line = table.lines[k];
    std::optional<SkippedRow> bad;
    for (int i = 0; i < 7 && !bad; ++i) {
      if (std::isfinite(table.columns[idx[i]][k])) continue;
      const auto text = table.text_cells.find({k, idx[i]});
      bad = SkippedRow{line, idx[i] + 1,
                       text != table.text_cells.end() ? std::string("expected a number in column '") +
                                                            need[i] + "', got '" + text->second + "'"
                                                      : std::string("expected a finite number in column '") +
                                                            need[i] + "', got an empty or non-finite cell"};
    }
    const double t = table.columns[idx[0]][k];
    if (!bad && !r.t.empty() && t <= r.t.back())
      bad = SkippedRow{line, idx[0] + 1,
                       "expected t > " + std::to_string(r.t.back()) + ", got " + std::to_string(t)};
    if (bad) {
      reject(std::move(*bad), skip_bad_rows, table.source, r.skipped);
      continue;
    }
    r.t.push_back(t);
    r.gyr.emplace_back(table.columns[idx[1]][k], table.columns[idx[2]][k], table.columns[idx[3]][k]);
    r.acc.emplace_back(table.columns[idx[4]][k], table.columns[idx[5]][k], table.columns[idx[6]][k]);
    if (has_mag) r.mag.emplace_back(table.columns[*mx][k], table.columns[*my][k], table.columns[*mz][k]);
  }
  std::stable_sort(r.skipped.begin(), r.skipped.end(),
                   [](const SkippedRow& a, const SkippedRow& b) { return a.line < b.line; });
  return r;
}

}  // namespace armtrack::imu
