// armtrack orient as a user runs it on a raw recording with bad rows in it: every bad row is named
// (line, column, what was expected) and skipped, every good row is kept, and the result is the
// same as on the file without the bad rows. A lost row is bridged.
#include <armtrack/io/session_folder.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/process.hpp"
#include "test_dir.hpp"

using armtrack::testing::run_command;
namespace fs = std::filesystem;

namespace {

std::string armtrack_bin() { return armtrack::testing::bin_dir() + "/armtrack"; }

std::vector<std::string> lines_of(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void write_lines(const fs::path& f, const std::vector<std::string>& lines) {
  std::ofstream out(f);
  for (const auto& l : lines) out << l << '\n';
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * 180.0 / M_PI;
}

}  // namespace

TEST(OrientCli, bad_rows_are_named_and_skipped_good_rows_kept_a_lost_row_bridged) {
  armtrack::io::testing::TempDir dir;
  int rc = -1;
  // The simulator's imu.csv is a raw recording with extra columns (its quaternion: ignored).
  const auto sim = run_command(
      armtrack_bin() + " sim --pattern circle --duration 6 -o " + (dir.path() / "s").string(), &rc);
  ASSERT_EQ(rc, 0) << sim;
  const auto clean = lines_of(dir.path() / "s/imu.csv");
  ASSERT_GT(clean.size(), 500u);

  // Four bad rows inserted after file lines 100, 200, 300 and 400 (the header is line 1).
  std::vector<std::string> bad = clean;
  bad.insert(bad.begin() + 400, "9.99,short,row");               // too few cells
  bad.insert(bad.begin() + 300, "0.001,1,0,0,0,0,0,9.8,0,0,0");  // time going backwards
  bad.insert(bad.begin() + 200, "2.5,1,0,0,0,0,0,9.8,0,nan,0");  // a NaN rate (gy)
  bad.insert(bad.begin() + 100, "1.5,1,0,0,0,0,0,9.8,0,0,abc");  // text for gz
  write_lines(dir.path() / "bad.csv", bad);
  write_lines(dir.path() / "clean.csv", clean);
  std::vector<std::string> gap = clean;
  gap.erase(gap.begin() + 250);  // one good row lost
  write_lines(dir.path() / "gap.csv", gap);

  const auto said_clean = run_command(armtrack_bin() + " orient " + (dir.path() / "clean.csv").string() +
                                          " -o " + (dir.path() / "q_clean.csv").string(),
                                      &rc);
  ASSERT_EQ(rc, 0) << said_clean;
  EXPECT_NE(said_clean.find("0 rows skipped, 0 missing samples bridged"), std::string::npos) << said_clean;

  const auto said_bad = run_command(armtrack_bin() + " orient " + (dir.path() / "bad.csv").string() + " -o " +
                                        (dir.path() / "q_bad.csv").string(),
                                    &rc);
  ASSERT_EQ(rc, 0) << said_bad;
  const std::string f = (dir.path() / "bad.csv").string();
  // Line numbers in bad.csv: each insertion shifts the later ones by one.
  for (const std::string& w : {f + ":101:11: expected a number in column 'gz', got 'abc' (row skipped)",
                               f + ":202:10: expected a finite number in column 'gy'",
                               f + ":303:1: expected t > ", f + ":404:4: expected 11 cells, got 3"})
    EXPECT_NE(said_bad.find("warning: " + w), std::string::npos) << w << "\n" << said_bad;
  EXPECT_NE(said_bad.find("4 rows skipped, 0 missing samples bridged"), std::string::npos) << said_bad;
  // Nothing good was lost: the same output as without the bad rows.
  EXPECT_EQ(lines_of(dir.path() / "q_bad.csv"), lines_of(dir.path() / "q_clean.csv"));

  const auto said_gap = run_command(armtrack_bin() + " orient " + (dir.path() / "gap.csv").string() + " -o " +
                                        (dir.path() / "q_gap.csv").string(),
                                    &rc);
  ASSERT_EQ(rc, 0) << said_gap;
  EXPECT_NE(said_gap.find("0 rows skipped, 1 missing samples bridged"), std::string::npos) << said_gap;
  const auto q_clean = armtrack::io::read_imu_csv(dir.path() / "q_clean.csv");
  const auto q_gap = armtrack::io::read_imu_csv(dir.path() / "q_gap.csv");
  ASSERT_EQ(q_gap.size() + 1, q_clean.size());
  for (size_t k = 0, j = 0; k < q_gap.size(); ++k, ++j) {
    if (j == 249) ++j;  // the lost row: vector index 250 is file line 251, sample index 249
    ASSERT_DOUBLE_EQ(q_gap[k].t, q_clean[j].t);
    EXPECT_LT(angle_deg(q_gap[k].q_W_B, q_clean[j].q_W_B), 0.05) << "t " << q_gap[k].t;
  }
}

TEST(OrientCli, a_file_without_good_rows_or_a_missing_file_is_said_plainly) {
  armtrack::io::testing::TempDir dir;
  write_lines(dir.path() / "none.csv", {"t,gx,gy,gz,ax,ay,az", "x,0,0,0,0,0,9.8", "0.01,0,0"});
  int rc = -1;
  const auto none = run_command(armtrack_bin() + " orient " + (dir.path() / "none.csv").string() + " -o " +
                                    (dir.path() / "q.csv").string(),
                                &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(none.find("expected at least 2 good samples, got 0"), std::string::npos) << none;
  EXPECT_FALSE(fs::exists(dir.path() / "q.csv"));
  const auto missing = run_command(armtrack_bin() + " orient " + (dir.path() / "nope.csv").string() + " -o " +
                                       (dir.path() / "q.csv").string(),
                                   &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(missing.find("nope.csv"), std::string::npos) << missing;
  const auto no_t = run_command(armtrack_bin() + " orient " + (dir.path() / "none.csv").string(), &rc);
  EXPECT_EQ(rc, 2) << no_t;  // no -o: the usage
}
