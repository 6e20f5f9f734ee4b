// Strict CSV reading and fast writing for the session folder (see csv.hpp).
#include "csv.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>

namespace armtrack::io::detail {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

FormatError format_error(const std::filesystem::path& file, std::size_t line, std::size_t column,
                         std::string_view expected, std::string_view got) {
  std::string shown(got.substr(0, 60));
  if (got.size() > 60) shown += "...";
  std::string msg = file.string() + ":" + std::to_string(line) + ":" + std::to_string(column) +
                    ": expected " + std::string(expected) + ", got '" + shown + "'";
  return FormatError(msg);
}

std::string read_whole_file(const std::filesystem::path& file) {
  FilePtr f(std::fopen(file.c_str(), "rb"));
  if (!f) throw format_error(file, 1, 1, "an existing, readable file", std::strerror(errno));
  // One allocation and one read for the whole file (a 10-minute imu.csv is 12 MB).
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  std::string text;
  if (!ec) {
    text.resize(static_cast<std::size_t>(size));
    text.resize(std::fread(text.data(), 1, text.size(), f.get()));
  }
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f.get())) > 0) text.append(buf, n);  // grew meanwhile, or a pipe
  if (std::ferror(f.get())) throw format_error(file, 1, 1, "a readable file", std::strerror(errno));
  return text;
}

FileText::FileText(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw format_error(file, 1, 1, "an existing, readable file", std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    map_size_ = static_cast<std::size_t>(st.st_size);
    void* p = ::mmap(nullptr, map_size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      map_ = p;
      ::madvise(map_, map_size_, MADV_SEQUENTIAL);
      view_ = std::string_view(static_cast<const char*>(map_), map_size_);
    }
  }
  ::close(fd);
  if (!map_) {
    copy_ = read_whole_file(file);
    view_ = copy_;
  }
}

FileText::~FileText() {
  if (map_) ::munmap(map_, map_size_);
}

CsvReader::CsvReader(std::filesystem::path file)
    : file_(std::move(file)), file_text_(file_), text_(file_text_.view()) {
  if (text_.rfind("\xEF\xBB\xBF", 0) == 0) pos_ = 3;  // UTF-8 byte-order mark from spreadsheets
  if (!next_row()) throw format_error(file_, 1, 1, "a header line", "an empty file");
  split(row_, header_);
  header_line_ = row_;
  header_line_no_ = line_no_;
}

std::size_t CsvReader::estimated_rows() const {
  return static_cast<std::size_t>(
             std::count(text_.begin() + static_cast<std::ptrdiff_t>(pos_), text_.end(), '\n')) +
         1;
}

void CsvReader::split(std::string_view line, std::vector<std::string_view>& cells) const {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

int CsvReader::find(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (trim(header_[i]) == name) return static_cast<int>(i);
  return -1;
}

int CsvReader::require(std::string_view name) const {
  const int i = find(name);
  if (i < 0)
    throw format_error(file_, header_line_no_, header_line_.size() + 1,
                       "a column '" + std::string(name) + "' in the header", header_line_);
  return i;
}

bool CsvReader::next_row() {
  while (pos_ < text_.size()) {
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    row_ = text_.substr(pos_, end - pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    ++line_no_;
    if (!row_.empty() && row_.back() == '\r') row_.remove_suffix(1);
    if (trim(row_).empty()) continue;  // blank lines (typically at the end) carry nothing
    if (!header_.empty()) split(row_, cells_);
    return true;
  }
  return false;
}

std::string_view CsvReader::text(int col) const {
  if (col < 0 || static_cast<std::size_t>(col) >= cells_.size()) {
    const std::string name = col >= 0 && static_cast<std::size_t>(col) < header_.size()
                                 ? std::string(trim(header_[static_cast<std::size_t>(col)]))
                                 : std::string("?");
    throw format_error(file_, line_no_, row_.size() + 1,
                       std::to_string(header_.size()) + " cells (a value for '" + name + "')",
                       std::to_string(cells_.size()) + " cells: " + std::string(row_));
  }
  return trim(cells_[static_cast<std::size_t>(col)]);
}

double CsvReader::number(int col, std::string_view what) const {
  const std::string_view cell = text(col);
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(x))
    fail(col, "a finite number (" + std::string(what) + ")", cell);
  return x;
}

void CsvReader::fail(int col, std::string_view expected, std::string_view got) const {
  std::size_t column = row_.size() + 1;
  if (col >= 0 && static_cast<std::size_t>(col) < cells_.size())
    column = static_cast<std::size_t>(cells_[static_cast<std::size_t>(col)].data() - row_.data()) + 1;
  throw format_error(file_, line_no_, column, expected, got);
}

void CsvReader::check_time_increasing(double t, int col) {
  if (have_prev_t_ && !(t > prev_t_)) {
    char prev[32];
    const auto r = std::to_chars(prev, prev + sizeof prev, prev_t_);
    fail(col, "a time after the previous row's " + std::string(prev, r.ptr) + " s (rows in time order)",
         text(col));
  }
  prev_t_ = t;
  have_prev_t_ = true;
}

void CsvWriter::number(double x) {
  sep();
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  buf_.append(buf, r.ptr);
}

void CsvWriter::integer(long long x) {
  sep();
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  buf_.append(buf, r.ptr);
}

void CsvWriter::cell(std::string_view s) {
  sep();
  buf_.append(s);
}

void CsvWriter::write_chunk() {
  if (!f_) {
    f_.reset(std::fopen(file_.c_str(), "wb"));
    if (!f_) throw format_error(file_, 1, 1, "a writable file", std::strerror(errno));
  }
  if (std::fwrite(buf_.data(), 1, buf_.size(), f_.get()) != buf_.size())
    throw format_error(file_, 1, 1, "a complete write", std::strerror(errno));
  buf_.clear();
}

void CsvWriter::flush() {
  write_chunk();
  const bool flushed = std::fflush(f_.get()) == 0;
  const int err = errno;
  const bool closed = std::fclose(f_.release()) == 0;
  if (!flushed || !closed)
    throw format_error(file_, 1, 1, "a complete write", std::strerror(flushed ? errno : err));
}

}  // namespace armtrack::io::detail
