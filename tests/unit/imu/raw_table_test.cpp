// Raw IMU tables (armtrack orient's input): strict reading names the first bad row's line and
// column; lenient reading leaves bad rows out, keeps every good one and says what it skipped.
#include <armtrack/imu/raw_table.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_dir.hpp"

using namespace armtrack::imu;
namespace fs = std::filesystem;

namespace {

std::string error_of(const fs::path& p, bool table_only) {
  try {
    const RawTable t = read_table(p.string());
    if (!table_only) raw_imu_from_table(t);
  } catch (const TableError& e) {
    return e.what();
  }
  return "";
}

// Two good rows (text in the unused column 'extra'), a blank line, then the bad row at line 5.
const std::string kHead = "t,gx,gy,gz,ax,ay,az,extra\n0,0,0,0,0,0,9.8,x1\n0.01,0,0,0,0,0,9.8,\n\n";

}  // namespace

TEST(RawTable, strict_reading_names_the_bad_rows_line_and_column_after_a_blank_line) {
  const armtrack::io::testing::TempDir dir;
  const auto p1 = dir.write("rt_text.csv", kHead + "0.02,0,zz,0,0,0,9.8,1\n");
  EXPECT_EQ(error_of(p1, true), "");  // text in a column is for its user to judge (the 'extra' x1 is fine)
  EXPECT_NE(error_of(p1, false).find(p1.string() + ":5:3: expected a number in column 'gy', got 'zz'"),
            std::string::npos)
      << error_of(p1, false);
  const auto p2 = dir.write("rt_nan.csv", kHead + "0.02,0,0,nan,0,0,9.8,1\n");
  EXPECT_EQ(error_of(p2, true), "");  // a number, only not finite: the table takes it...
  EXPECT_NE(error_of(p2, false).find(":5:4: expected a finite number in column 'gz'"), std::string::npos)
      << error_of(p2, false);  // ...the IMU rows do not
  const auto p3 = dir.write("rt_back.csv", kHead + "0.005,0,0,0,0,0,9.8,1\n");
  EXPECT_NE(error_of(p3, false).find(":5:1: expected t > 0.010000, got 0.005000"), std::string::npos)
      << error_of(p3, false);
  const auto p4 = dir.write("rt_short.csv", kHead + "0.02,0,0\n");
  EXPECT_NE(error_of(p4, true).find(":5:4: expected 8 cells, got 3"), std::string::npos)
      << error_of(p4, true);
}

TEST(RawTable, lenient_reading_skips_bad_rows_and_keeps_every_good_one) {
  const armtrack::io::testing::TempDir dir;
  const auto p = dir.write("rt_lenient.csv", kHead +
                                                 "0.02,0,zz,0,0,0,9.8,1\n"     // 5: not a number
                                                 "0.03,0,0,nan,0,0,9.8,1\n"    // 6: not finite
                                                 "0.005,0,0,0,0,0,9.8,1\n"     // 7: time going back
                                                 "0.04,0,0\n"                  // 8: cells missing
                                                 "0.05,0.1,0.2,0.3,1,2,3,4\n"  // 9: good
                                                 "0.06,0,0,0,0,0,9.8,\n");     // 10: good
  const RawTable t = read_table(p.string(), true);
  EXPECT_EQ(t.rows(), 7u);  // every line but 8, the one with cells missing
  ASSERT_EQ(t.skipped.size(), 1u);
  EXPECT_EQ(t.skipped[0].line, 8u);
  EXPECT_EQ(t.skipped[0].column, 4u);
  const RawImu r = raw_imu_from_table(t, true);
  ASSERT_EQ(r.t.size(), 4u);
  EXPECT_DOUBLE_EQ(r.t[2], 0.05);
  EXPECT_DOUBLE_EQ(r.t[3], 0.06);
  EXPECT_DOUBLE_EQ(r.gyr[2].z(), 0.3);
  EXPECT_DOUBLE_EQ(r.acc[2].z(), 3.0);
  ASSERT_EQ(r.skipped.size(), 4u);  // in line order, with what was expected
  const size_t lines[] = {5, 6, 7, 8};
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(r.skipped[i].line, lines[i]);
  EXPECT_EQ(r.skipped[0].what, "expected a number in column 'gy', got 'zz'");
  EXPECT_EQ(r.skipped[0].column, 3u);
  EXPECT_NE(r.skipped[1].what.find("finite number in column 'gz'"), std::string::npos);
  EXPECT_EQ(r.skipped[1].column, 4u);
  EXPECT_NE(r.skipped[2].what.find("expected t > 0.010000"), std::string::npos);
}
