#pragma once
// Numeric CSV tables with a header row (raw IMU recordings such as the BROAD trials), plain or gzip'ed
// (.gz is detected by its magic bytes). Empty cells read as NaN. Errors name FILE:LINE:COLUMN.
// Strict reading throws at the first bad row; lenient reading (skip_bad_rows) leaves the bad rows
// out, keeps every good one and lists what was skipped and why.
#include <Eigen/Core>

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace armtrack::imu {

class TableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A row left out by lenient reading: where, and what was expected there.
struct SkippedRow {
  size_t line = 0, column = 0;  ///< 1-based, in the file
  std::string what;             ///< "expected ..., got ..."
};

struct RawTable {
  std::string source;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  ///< columns[c][row]
  std::vector<size_t> lines;                 ///< the file's line number of each row
  std::vector<SkippedRow> skipped;           ///< lenient reading: the rows left out
  /// Cells that are not numbers (read as NaN): {row, column} -> the text. A column nobody uses
  /// may hold text; a user of a column reports its text cells.
  std::map<std::pair<size_t, size_t>, std::string> text_cells;
  size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  /// Index of a column, or nullopt.
  std::optional<size_t> find(const std::string& name) const;
  /// Index of a column; throws TableError naming the file and the missing column.
  size_t require(const std::string& name) const;
};

/// Reads the whole table. Throws TableError (an unreadable file or header always; a row with too
/// few cells unless skip_bad_rows, which skips it into `skipped`).
RawTable read_table(const std::string& path, bool skip_bad_rows = false);

/// A raw IMU recording: t, gyro, accelerometer, optional magnetometer.
struct RawImu {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> gyr, acc, mag;  ///< mag empty when the file has no mx,my,mz (a sample's
                                               ///< may be non-finite: no field for that sample)
  std::vector<SkippedRow> skipped;             ///< the table's skipped rows, then this step's
};
/// Picks t,gx,gy,gz,ax,ay,az[,mx,my,mz] out of a table; checks t increases and those cells are
/// finite numbers: throws TableError at the first row that is not so, or with skip_bad_rows leaves
/// it out.
RawImu raw_imu_from_table(const RawTable& table, bool skip_bad_rows = false);

}  // namespace armtrack::imu
