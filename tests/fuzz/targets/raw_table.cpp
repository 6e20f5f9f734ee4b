// Fuzz target: the raw IMU table (imu::read_table, plain or gzip'ed, and imu::raw_imu_from_table),
// strict and lenient. Must hold: a TableError names FILE:LINE:COLUMN; lenient reading keeps what
// strict reading keeps when strict reading accepts; every row kept by raw_imu_from_table has
// finite cells and increasing time, and the kept and skipped rows never outnumber the file's lines.
#include <armtrack/imu/raw_table.hpp>

#include <algorithm>
#include <cmath>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {
std::optional<imu::RawImu> imu_of(const imu::RawTable& t, bool lenient, const std::string& path) {
  try {
    return imu::raw_imu_from_table(t, lenient);
  } catch (const imu::TableError& e) {
    fuzz::require_place(e.what(), path, "raw_imu_from_table");
    return std::nullopt;
  }
}

void check_imu(const imu::RawImu& r, size_t lines) {
  fuzz::require(r.t.size() == r.gyr.size() && r.t.size() == r.acc.size() &&
                    (r.mag.empty() || r.mag.size() == r.t.size()),
                "raw imu: columns of different lengths");
  fuzz::require(r.t.size() <= lines, "raw imu: more rows than lines");
  for (size_t i = 0; i < r.t.size(); ++i) {
    fuzz::require(std::isfinite(r.t[i]) && r.gyr[i].allFinite() && r.acc[i].allFinite(),
                  "raw imu: a non-finite cell kept");
    fuzz::require(i == 0 || r.t[i] > r.t[i - 1], "raw imu: time not increasing");
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch("raw.csv", data, size).string();
  // Lines of the text (a gzip'ed table has more than its bytes show: no bound then).
  const bool gz = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const size_t lines = gz ? SIZE_MAX : static_cast<size_t>(std::count(data, data + size, '\n')) + 1;
  std::optional<imu::RawTable> strict, lenient;
  try {
    strict = imu::read_table(path, false);
  } catch (const imu::TableError& e) {
    fuzz::require_place(e.what(), path, "read_table");
  }
  try {
    lenient = imu::read_table(path, true);
  } catch (const imu::TableError& e) {
    fuzz::require_place(e.what(), path, "read_table (lenient)");
  }
  if (strict) {
    fuzz::require(lenient.has_value(), "read_table: lenient reading refused what strict reading accepted");
    fuzz::require(lenient->rows() == strict->rows() && lenient->skipped.empty(),
                  "read_table: lenient reading differs from an accepted strict reading");
  }
  if (!lenient) return 0;
  for (const auto& col : lenient->columns)
    fuzz::require(col.size() == lenient->rows(), "read_table: columns of different lengths");
  if (auto r = imu_of(*lenient, true, path)) check_imu(*r, lines);
  if (auto r = imu_of(*lenient, false, path)) check_imu(*r, lines);
  return 0;
}
