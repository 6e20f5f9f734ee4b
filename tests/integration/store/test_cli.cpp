// Record -> armtrack sessions list -> export -> compare with the source samples.
#include <gtest/gtest.h>
#include <armtrack/store/session_writer.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/process.hpp"
#include "fixtures.hpp"
#include "spec_readers.hpp"

using armtrack::testing::run_command;

namespace armtrack::store {
namespace {
using namespace testing;

std::string tool() {
  // ARMTRACK_BIN_DIR from the test environment; else beside this test: BUILD/tests -> BUILD/bin.
  if (const char* bin = std::getenv("ARMTRACK_BIN_DIR"); bin && *bin)
    return std::string(bin) + "/armtrack-sessions";
  const auto self = std::filesystem::read_symlink("/proc/self/exe");
  return (self.parent_path().parent_path() / "bin" / "armtrack-sessions").string();
}

TEST(StoreCli, record_list_export_compare) {
  TempDir dir;
  const auto db = (dir.path / "s.db").string();
  {
    SessionWriter w(db);
    const auto key = w.open_session(meta("P11", "20251212T000000Z-cli1"));
    for (std::uint64_t i = 0; i < 1000; ++i) {
      w.append(key, imu(i));
      w.append(key, arm_state(i));
      if (i % 4 == 0) w.append(key, detection(i / 4));
    }
    w.close_session(key, kT0 + 1000 * kImuPeriod);
  }
  int rc = -1;
  const auto list = run_command(tool() + " list --db " + db, &rc);
  EXPECT_EQ(rc, 0) << list;
  EXPECT_NE(list.find("P11"), std::string::npos) << list;
  EXPECT_NE(list.find("complete"), std::string::npos) << list;
  EXPECT_NE(list.find("10.0s"), std::string::npos) << list;
  const auto info = run_command(tool() + " info 1 --db " + db, &rc);
  EXPECT_EQ(rc, 0) << info;
  EXPECT_NE(info.find("ImuSample"), std::string::npos) << info;

  const auto trc = (dir.path / "s.trc").string();
  EXPECT_EQ((run_command(tool() + " export 1 --format trc -o " + trc + " --db " + db, &rc), rc), 0);
  const auto t = read_trc(trc);
  ASSERT_EQ(t.rows.size(), 1000u);
  // The fixture subject faces +y: OpenSim X = +y, Y = +z, Z = +x (mm).
  for (std::size_t i = 0; i < 1000; i += 97) {
    const auto ref = arm_state(i);
    EXPECT_NEAR(t.rows[i][2 + 6 + 0], 1000.0 * ref.p_wrist_W[1], 1e-4);
    EXPECT_NEAR(t.rows[i][2 + 6 + 1], 1000.0 * ref.p_wrist_W[2], 1e-4);
    EXPECT_NEAR(t.rows[i][2 + 6 + 2], 1000.0 * ref.p_wrist_W[0], 1e-4);
  }
  const auto c3d = (dir.path / "s.c3d").string();
  EXPECT_EQ((run_command(tool() + " export 1 --format c3d -o " + c3d + " --db " + db, &rc), rc), 0);
  const auto c = read_c3d(c3d);
  ASSERT_EQ(c.frames.size(), 1000u);
  EXPECT_NEAR(c.frames[500][1][2], 1000.0 * arm_state(500).p_elbow_W[2], 1e-3);

  const auto folder = (dir.path / "folder").string();
  EXPECT_EQ((run_command(tool() + " export 1 --format folder -o " + folder + " --db " + db, &rc), rc), 0);
  std::ifstream imu_csv(folder + "/imu.csv");
  std::string header, line;
  std::getline(imu_csv, header);
  std::size_t n = 0;
  while (std::getline(imu_csv, line)) ++n;
  EXPECT_EQ(n, 1000u);

  const auto report = (dir.path / "r.html").string(), json = (dir.path / "r.json").string();
  EXPECT_EQ((run_command(tool() + " report 1 -o " + report + " --json " + json + " --db " + db, &rc), rc), 0);
  EXPECT_TRUE(std::filesystem::file_size(report) > 2000);

  const auto bad = run_command(tool() + " export 1 --format xyz -o x --db " + db, &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(bad.find("expected folder, csv, trc, mot, c3d or mcap"), std::string::npos) << bad;
  const auto missing = run_command(tool() + " info 42 --db " + db, &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(missing.find("no session '42'"), std::string::npos) << missing;
  EXPECT_EQ((run_command(tool() + " delete 1 --yes --db " + db, &rc), rc), 0);
  EXPECT_NE(run_command(tool() + " list --db " + db).find("0 session(s)"), std::string::npos);
}

TEST(StoreCli, report_uses_a_smoothed_refusion_made_once_and_live_on_request) {
  TempDir dir;
  const auto db = (dir.path / "s.db").string(), sim = (dir.path / "sim").string();
  const auto sim_tool = std::filesystem::path(tool()).parent_path() / "armtrack-sim";
  int rc = -1;
  const auto made = run_command(sim_tool.string() + " --pattern reach --duration 8 -o " + sim, &rc);
  ASSERT_EQ(rc, 0) << made;
  ASSERT_EQ((run_command(tool() + " import " + sim + " --db " + db, &rc), rc), 0);
  const auto report = (dir.path / "r.html").string();
  const auto first = run_command(tool() + " report 1 -o " + report + " --db " + db, &rc);
  EXPECT_EQ(rc, 0) << first;
  EXPECT_NE(first.find("fused again with the offline smoother for the report (track 'smoothed'"),
            std::string::npos)
      << first;
  const auto info = run_command(tool() + " info 1 --db " + db, &rc);
  EXPECT_NE(info.find("ekf-lm+smooth"), std::string::npos) << info;
  // The next report finds the smoothed track: no second re-fusion, the same figures.
  const auto second = run_command(tool() + " report 1 -o " + report + " --db " + db, &rc);
  EXPECT_EQ(rc, 0) << second;
  EXPECT_EQ(second.find("fused again"), std::string::npos) << second;
  EXPECT_NE(first.find(second), std::string::npos) << first << "\n" << second;
  const auto tracks = run_command(tool() + " info 1 --db " + db);
  ASSERT_NE(tracks.find("track smoothed"), std::string::npos) << tracks;
  EXPECT_EQ(tracks.find("track smoothed"), tracks.rfind("track smoothed")) << tracks;  // made once
  // --track names the track: the live one is not re-fused.
  const auto live = run_command(tool() + " report 1 --track live -o " + report + " --db " + db, &rc);
  EXPECT_EQ(rc, 0) << live;
  EXPECT_EQ(live.find("fused again"), std::string::npos) << live;
}

TEST(StoreCli, refuses_a_foreign_file_given_as_db) {
  TempDir dir;
  const auto f = dir.path / "notes.txt";
  { std::ofstream(f) << "not a database\n"; }
  int rc = -1;
  const auto out = run_command(tool() + " list --db " + f.string(), &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("refusing to use"), std::string::npos) << out;
}

}  // namespace
}  // namespace armtrack::store
