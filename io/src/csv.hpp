#pragma once
// Internal: a strict, allocation-light CSV reader and a fast writer for the session folder files.
// The whole file is read at once and cells are parsed with std::from_chars (no iostream per cell):
// the fuse benchmark parses 60 000 IMU rows in a few milliseconds this way.
#include <armtrack/io/session_folder.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace armtrack::io::detail {

/// "FILE:LINE:COLUMN: expected WHAT, got GOT" (GOT quoted, shortened when long).
[[nodiscard]] FormatError format_error(const std::filesystem::path& file, std::size_t line,
                                       std::size_t column, std::string_view expected, std::string_view got);

/// Reads the whole file; throws FormatError (line 1, column 1) when it is missing or unreadable.
std::string read_whole_file(const std::filesystem::path& file);

/// A whole file's bytes, memory-mapped read-only (no copy: a 10-minute imu.csv is 12 MB), or read
/// into memory when it cannot be mapped (empty file, pipe). Throws FormatError at FILE:1:1.
class FileText {
 public:
  explicit FileText(const std::filesystem::path& file);
  ~FileText();
  FileText(const FileText&) = delete;
  FileText& operator=(const FileText&) = delete;
  std::string_view view() const { return view_; }

 private:
  void* map_ = nullptr;
  std::size_t map_size_ = 0;
  std::string copy_;
  std::string_view view_;
};

/// One CSV file with a named header. Columns are looked up by name, extra columns are ignored.
class CsvReader {
 public:
  /// Loads FILE and splits its header; throws FormatError for a missing file or an empty one.
  explicit CsvReader(std::filesystem::path file);

  /// Index of a header column; throws FormatError naming the missing column.
  int require(std::string_view name) const;
  /// Index of a header column, or -1 when absent.
  int find(std::string_view name) const;

  /// An upper estimate of the number of data rows left (for reserve()).
  std::size_t estimated_rows() const;
  /// Advances to the next non-blank data row; false at the end of the file.
  bool next_row();
  /// The cell of the current row as a finite number; throws FormatError at its line and column.
  double number(int col, std::string_view what) const;
  /// The trimmed text of a cell of the current row (a missing cell throws).
  std::string_view text(int col) const;
  /// True when the cell is empty (or only blanks).
  bool empty(int col) const { return text(col).empty(); }
  /// Throws FormatError at the current row and the cell's column.
  [[noreturn]] void fail(int col, std::string_view expected, std::string_view got) const;
  /// Checks t > previous time (rows in strictly increasing time) and remembers it.
  void check_time_increasing(double t, int col);

  std::size_t line() const { return line_no_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  void split(std::string_view line, std::vector<std::string_view>& cells) const;

  std::filesystem::path file_;
  FileText file_text_;
  std::string_view text_;
  std::size_t pos_ = 0;      // start of the next unread line in text_
  std::size_t line_no_ = 0;  // 1-based number of the current line
  std::string_view row_;
  std::vector<std::string_view> header_;
  std::string_view header_line_;
  std::size_t header_line_no_ = 1;
  std::vector<std::string_view> cells_;
  double prev_t_ = 0.0;
  bool have_prev_t_ = false;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

/// Buffered writer: appends cells with std::to_chars (shortest round-trip form) and writes the file in
/// chunks of kChunk bytes (opened on the first), so that a large file never sits whole in memory (a
/// 35 MB states.csv grown in one string cost its copies and page faults: a fifth of a fuse's sys time).
class CsvWriter {
 public:
  explicit CsvWriter(std::filesystem::path file) : file_(std::move(file)) { buf_.reserve(kChunk + 4096); }
  void header(std::string_view h) {
    buf_.append(h);
    buf_.push_back('\n');
  }
  void number(double x);          ///< a cell, preceded by ',' unless first in the row
  void integer(long long x);      ///< an integer cell
  void cell(std::string_view s);  ///< a text cell (no quoting: the formats never need it)
  void empty_cell() { sep(); }
  void end_row() {
    buf_.push_back('\n');
    first_ = true;
    if (buf_.size() >= kChunk) write_chunk();
  }
  /// Writes the rest and closes the file; throws FormatError when it cannot be written (here or at
  /// an earlier end_row()).
  void flush();

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;
  void sep() {
    if (!first_) buf_.push_back(',');
    first_ = false;
  }
  void write_chunk();  // opens the file if needed, writes buf_ and empties it
  std::filesystem::path file_;
  FilePtr f_;  // open from the first chunk until flush(); a writer not flushed leaves a partial file
  std::string buf_;
  bool first_ = true;
};

}  // namespace armtrack::io::detail
