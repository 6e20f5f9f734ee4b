// The store file: created on first use, refuses what is not ours, reads back what was written.
#include <gtest/gtest.h>
#include <armtrack/store/database.hpp>
#include <armtrack/store/session_writer.hpp>

#include <sqlite3.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "fixtures.hpp"

namespace armtrack::store {
namespace {
using namespace testing;
namespace fs = std::filesystem;

std::int64_t count_rows(const Database& db) {
  std::int64_t n = 0;
  for (const char* t : {"imu_samples", "detections", "arm_states", "arm_tracks", "node_health"}) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db.handle(), (std::string("SELECT count(*) FROM ") + t).c_str(), -1, &s, nullptr);
    if (sqlite3_step(s) == SQLITE_ROW) n += sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
  }
  return n;
}

void record_one(const fs::path& db, int imu_samples, bool close = true) {
  SessionWriter w(db);
  const auto key = w.open_session(meta("P01", "20251212T000000Z-0001"));
  for (int i = 0; i < imu_samples; ++i) {
    w.append(key, imu(static_cast<std::uint64_t>(i)));
    w.append(key, arm_state(static_cast<std::uint64_t>(i)));
    if (i % 4 == 0) w.append(key, detection(static_cast<std::uint64_t>(i / 4)));
  }
  if (close) w.close_session(key, kT0 + imu_samples * kImuPeriod);
  w.flush();
  EXPECT_EQ(w.error(), "");
}

TEST(StoreDatabase, creates_file_and_folder_on_first_use) {
  TempDir dir;
  const auto file = dir.path / "a" / "b" / "sessions.db";
  { Database db(file); }
  EXPECT_TRUE(fs::exists(file));
  Database again(file);
  EXPECT_TRUE(again.list_sessions().empty());
}

TEST(StoreDatabase, default_path_follows_xdg_data_home) {
  const char* old = std::getenv("XDG_DATA_HOME");
  const std::string saved = old ? old : "";
  ::setenv("XDG_DATA_HOME", "/tmp/xdg-test", 1);
  EXPECT_EQ(default_db_path(), fs::path("/tmp/xdg-test/armtrack/sessions.db"));
  ::setenv("XDG_DATA_HOME", "", 1);
  EXPECT_EQ(default_db_path().filename(), "sessions.db");
  EXPECT_NE(default_db_path().string().find(".local/share/armtrack"), std::string::npos);
  if (old)
    ::setenv("XDG_DATA_HOME", saved.c_str(), 1);
  else
    ::unsetenv("XDG_DATA_HOME");
}

TEST(StoreDatabase, keeps_estimates_at_float32_precision_and_nothing_else_changes) {
  ArmStateRecord r = arm_state(3);
  r.p_wrist_W = {0.1, 1e39, std::numeric_limits<double>::infinity()};
  r.cov_wrist_W[4] = 1.0 / 3.0;
  const ArmStateRecord s = stored_precision(r);
  EXPECT_EQ(s.p_wrist_W[0], static_cast<double>(0.1f));
  EXPECT_NE(s.p_wrist_W[0], 0.1);
  EXPECT_NEAR(s.p_wrist_W[0], 0.1, 1e-8);  // 10 nm at most, far below any estimate's error
  EXPECT_EQ(s.p_wrist_W[1], 1e39);         // beyond float32: kept as it is
  EXPECT_TRUE(std::isinf(s.p_wrist_W[2]));
  EXPECT_NEAR(s.cov_wrist_W[4], 1.0 / 3.0, 1e-7);
  EXPECT_EQ(s.t_meas_ns, r.t_meas_ns);
  EXPECT_EQ(s.t_recv_ns, r.t_recv_ns);
  EXPECT_EQ(s.sequence_number, r.sequence_number);
  EXPECT_EQ(s.flags, r.flags);
  const ArmStateRecord again = stored_precision(s);  // idempotent: a copy of a copy is the copy
  EXPECT_EQ(again.p_wrist_W, s.p_wrist_W);
  EXPECT_EQ(again.cov_wrist_W, s.cov_wrist_W);
  EXPECT_EQ(again.elbow_flexion_deg, s.elbow_flexion_deg);
}

TEST(StoreDatabase, reads_back_every_field_recorded) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  record_one(file, 400);
  Database db(file);
  const auto sessions = db.list_sessions();
  ASSERT_EQ(sessions.size(), 1u);
  const auto& s = sessions[0];
  EXPECT_EQ(s.status, SessionStatus::kComplete);
  EXPECT_EQ(s.meta.patient_id, "P01");
  EXPECT_EQ(s.meta.pattern, "circle");
  EXPECT_EQ(s.meta.t_end_ns, kT0 + 400 * kImuPeriod);
  EXPECT_DOUBLE_EQ(s.meta.camera.K(0, 0), 600.0);
  EXPECT_DOUBLE_EQ(s.meta.camera.t_cw.z(), 2.0);
  EXPECT_DOUBLE_EQ(s.meta.subject.p_shoulder_W.z(), 1.4);
  const auto rows = db.imu(s.key);
  ASSERT_EQ(rows.size(), 400u);
  const auto ref = imu(123);
  EXPECT_EQ(rows[123].t_meas_ns, ref.t_meas_ns);
  EXPECT_EQ(rows[123].t_recv_ns, ref.t_recv_ns);
  EXPECT_EQ(rows[123].q_W_B, ref.q_W_B);
  EXPECT_EQ(rows[123].f_B, ref.f_B);
  EXPECT_EQ(rows[123].flags, ref.flags);
  const auto dets = db.detections(s.key);
  ASSERT_EQ(dets.size(), 100u);
  EXPECT_EQ(dets[49].state, DetectionState::kOccluded);
  EXPECT_DOUBLE_EQ(dets[10].u_px, detection(10).u_px);
  const auto track = db.track(s.key, "live");
  ASSERT_TRUE(track);
  const auto arm = db.arm_states(track->id);
  ASSERT_EQ(arm.size(), 400u);
  const auto stored = stored_precision(arm_state(77));  // estimates are kept at float32 precision
  EXPECT_EQ(arm[77].p_wrist_W, stored.p_wrist_W);
  EXPECT_EQ(arm[77].elbow_flexion_deg, stored.elbow_flexion_deg);
  EXPECT_NE(arm[77].elbow_flexion_deg, arm_state(77).elbow_flexion_deg);  // (it was not float32 before)
  EXPECT_EQ(arm[77].cov_elbow_W, stored.cov_elbow_W);
  const auto stats = db.topic_stats(s.key);
  EXPECT_NEAR(stats[0].rate_hz, 100.0, 1e-6);
  EXPECT_NEAR(stats[1].rate_hz, 25.0, 1e-6);
}

// A file as schema 1 wrote it: this build's file without the elbow covariance columns, version 1.
void downgrade_to_schema_1(const fs::path& file) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  for (int i = 0; i < 9; ++i) {
    const std::string sql = "ALTER TABLE arm_states DROP COLUMN ce" + std::to_string(i);
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  }
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version=1", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(StoreDatabase, migrates_a_schema_1_file_and_keeps_its_states) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  record_one(file, 100);
  downgrade_to_schema_1(file);
  {
    // Read-only (a watcher) reads it as it is: the elbow covariance it never had reads as 0.
    Database old(file, OpenOptions::watcher());
    const auto key = old.list_sessions().at(0).key;
    const auto arm = old.arm_states(old.track(key, "live")->id);
    ASSERT_EQ(arm.size(), 100u);
    EXPECT_EQ(arm[5].p_wrist_W, stored_precision(arm_state(5)).p_wrist_W);
    EXPECT_EQ(arm[5].cov_elbow_W, (std::array<double, 9>{}));
  }
  Database db(file);
  sqlite3_stmt* version = nullptr;
  sqlite3_prepare_v2(db.handle(), "PRAGMA user_version", -1, &version, nullptr);
  ASSERT_EQ(sqlite3_step(version), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(version, 0), kSchemaVersion);
  sqlite3_finalize(version);
  const auto key = db.list_sessions().at(0).key;
  std::vector<ArmStateRecord> rows{arm_state(7)};
  db.add_track(key, "smoothed", "ekf-lm+smooth", "", rows);
  const auto live = db.arm_states(db.track(key, "live")->id);
  ASSERT_EQ(live.size(), 100u);
  EXPECT_EQ(live[99].p_elbow_W, stored_precision(arm_state(99)).p_elbow_W);
  EXPECT_EQ(live[99].cov_elbow_W, (std::array<double, 9>{}));
  const auto smoothed = db.arm_states(db.track(key, "smoothed")->id);
  ASSERT_EQ(smoothed.size(), 1u);
  EXPECT_EQ(smoothed[0].cov_elbow_W, stored_precision(arm_state(7)).cov_elbow_W);
}

TEST(StoreDatabase, refuses_a_text_file_and_leaves_it_unchanged) {
  TempDir dir;
  const auto file = dir.path / "notes.db";
  { std::ofstream(file) << "shopping list: milk, eggs\n"; }
  try {
    Database db(file);
    FAIL() << "opened a text file";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("expected an SQLite 3 database"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos);
  }
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "shopping list: milk, eggs");
}

TEST(StoreDatabase, refuses_another_applications_sqlite_file) {
  TempDir dir;
  const auto file = dir.path / "other.db";
  {
    sqlite3* db = nullptr;
    sqlite3_open(file.c_str(), &db);
    sqlite3_exec(db, "CREATE TABLE photos (id INTEGER); INSERT INTO photos VALUES (1);", nullptr, nullptr,
                 nullptr);
    sqlite3_close(db);
  }
  const auto size = fs::file_size(file);
  try {
    Database db(file);
    FAIL() << "opened a foreign database";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("application_id"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fs::file_size(file), size);
  sqlite3* db = nullptr;
  sqlite3_open(file.c_str(), &db);
  EXPECT_EQ(sqlite3_exec(db, "SELECT * FROM photos", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(StoreDatabase, refuses_a_truncated_file_with_a_message) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  record_one(file, 3000);
  {
    Database db(file);
    db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  const auto full = fs::file_size(file);
  fs::resize_file(file, full / 2);
  try {
    Database db(file);
    FAIL() << "opened a truncated database";
  } catch (const DamagedStoreError& e) {
    EXPECT_NE(std::string(e.what()).find("is damaged"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Nothing was changed"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fs::file_size(file), full / 2);
}

TEST(StoreDatabase, marks_sessions_left_open_as_interrupted) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  {
    // A writer that disappears without closing (the kill -9 case is an integration test): emulate by
    // writing the open session and samples directly, then reopening.
    SessionWriter w(file);
    const auto key = w.open_session(meta("P02", "S1"));
    for (std::uint64_t i = 0; i < 50; ++i) w.append(key, imu(i));
    w.flush();
    Database raw(file);
    EXPECT_EQ(raw.recovered_sessions(), 0);  // the writer's lock is held: not touched
    EXPECT_EQ(raw.list_sessions()[0].status, SessionStatus::kOpen);
  }
  Database db(file);
  const auto s = db.list_sessions().at(0);
  EXPECT_EQ(s.status, SessionStatus::kInterrupted);
  EXPECT_EQ(s.meta.t_end_ns, imu(49).t_meas_ns);
}

TEST(StoreDatabase, refusion_adds_a_track_and_delete_removes_everything) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  record_one(file, 200);
  Database db(file);
  const auto key = db.list_sessions().at(0).key;
  std::vector<ArmStateRecord> rows;
  for (std::uint64_t i = 0; i < 150; ++i) rows.push_back(arm_state(i));
  db.add_track(key, "refusion-1", "ekf-lm+smooth", "--smooth", rows);
  const auto tracks = db.tracks(key);
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].samples, 200);
  EXPECT_EQ(tracks[1].samples, 150);
  EXPECT_EQ(db.track(key, "")->name, "refusion-1");
  EXPECT_TRUE(db.delete_session(key));
  EXPECT_FALSE(db.delete_session(key));
  EXPECT_TRUE(db.list_sessions().empty());
  EXPECT_EQ(count_rows(db), 0);
}

// The page cache's bound is the writer's option (8 MiB by default, as one patient's recorder at
// home; larger for a store of many patients), and a bound of nothing is refused.
TEST(StoreDatabase, page_cache_is_bounded_by_the_option) {
  TempDir dir;
  const auto cache_kib = [](const Database& db) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db.handle(), "PRAGMA cache_size", -1, &s, nullptr);
    const std::int64_t v = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
    sqlite3_finalize(s);
    return v;
  };
  EXPECT_EQ(cache_kib(Database(dir.path / "home.db")), -8 * 1024);
  OpenOptions many;
  many.cache_mib = OpenOptions::kManyPatientsCacheMib;
  EXPECT_EQ(cache_kib(Database(dir.path / "hospital.db", many)), -64 * 1024);
  OpenOptions none;
  none.cache_mib = 0;
  EXPECT_THROW(Database(dir.path / "none.db", none), StoreError);
}

}  // namespace
}  // namespace armtrack::store
