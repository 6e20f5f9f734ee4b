// Replication (store/replication.hpp): a home's sessions copied into a hospital's store batch by
// batch, identical, idempotent, resumable, checked against the home's final manifest.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <armtrack/store/replication.hpp>
#include <armtrack/store/session_writer.hpp>

#include "fixtures.hpp"

namespace armtrack::store {
namespace {
using testing::TempDir;

// A home store with one closed session: 300 IMU, 75 detections, 300 arm states, 5 health rows.
SessionKey record_session(const std::filesystem::path& db, const std::string& sid, int n = 300) {
  SessionWriter w(db);
  const auto key = w.open_session(testing::meta("P1", sid));
  for (int i = 0; i < n; ++i) {
    w.append(key, testing::imu(static_cast<std::uint64_t>(i)));
    w.append(key, testing::arm_state(static_cast<std::uint64_t>(i)));
    if (i % 4 == 0) w.append(key, testing::detection(static_cast<std::uint64_t>(i / 4)));
    if (i % 60 == 0) {
      HealthRecord h;
      h.node = "fusion";
      h.topic = "armtrack/imu";
      h.t_ns = testing::kT0 + i * testing::kImuPeriod;
      h.status = "ok";
      w.append(key, h);
    }
  }
  w.close_session(key, testing::kT0 + n * testing::kImuPeriod);
  w.flush();
  return key;
}

// Everything the source has after the sink's marks, in batches of `rows` rows; returns batches sent.
int copy_all(ReplicationSource& src, ReplicationSink& sink, SessionKey key, std::size_t rows = 64) {
  const Manifest m = src.manifest(key, true);
  const auto r = sink.apply(m);
  int sent = 0;
  for (const auto& d : m.streams) {
    std::int64_t after = 0;
    for (const auto& mk : r.marks)
      if (mk.stream == d.stream) after = mk.cursor;
    while (true) {
      auto b = src.read(key, d.stream, after, d.last, rows, 1 << 20);
      if (b.rows == 0) break;
      const auto res = sink.apply({{m.patient_id, m.session_id, d.stream, b}});
      EXPECT_TRUE(res[0].stored) << res[0].error;
      after = b.last;
      ++sent;
    }
  }
  return sent;
}

TEST(Replication, copies_every_stream_identically_and_checks_it) {
  TempDir dir;
  const auto key = record_session(dir.path / "home.db", "S1");
  ReplicationSource src(dir.path / "home.db");
  ReplicationSink sink(dir.path / "hospital.db");
  EXPECT_GT(copy_all(src, sink, key), 10);
  const auto result = sink.apply(src.manifest(key, true));
  EXPECT_EQ(result.verdict, ReplicationSink::Verdict::kComplete) << result.detail;
  EXPECT_EQ(result.outstanding, 0);

  Database home(dir.path / "home.db", OpenOptions::watcher());
  Database hosp(dir.path / "hospital.db", OpenOptions::watcher());
  const auto h = hosp.find_session("S1");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->meta.pattern, "circle");
  EXPECT_EQ(h->status, SessionStatus::kComplete);
  EXPECT_EQ(hosp.imu(h->key).size(), 300u);
  EXPECT_EQ(hosp.detections(h->key).size(), 75u);
  EXPECT_EQ(hosp.health(h->key).size(), 5u);
  const auto a = home.imu(key), b = hosp.imu(h->key);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_meas_ns, b[i].t_meas_ns);
    EXPECT_EQ(a[i].t_recv_ns, b[i].t_recv_ns);  // the home's receipt time, unchanged
    EXPECT_EQ(a[i].f_B, b[i].f_B);
  }
  const auto ha = home.arm_states(home.track(key)->id), hb = hosp.arm_states(hosp.track(h->key)->id);
  ASSERT_EQ(ha.size(), hb.size());
  EXPECT_EQ(ha.back().p_wrist_W, hb.back().p_wrist_W);
  const auto states = link_states(hosp);
  ASSERT_EQ(states.count(h->key), 1u);
  EXPECT_TRUE(states.at(h->key).complete);
}

TEST(Replication, stores_a_batch_delivered_twice_once) {
  TempDir dir;
  const auto key = record_session(dir.path / "home.db", "S1");
  ReplicationSource src(dir.path / "home.db");
  ReplicationSink sink(dir.path / "hospital.db");
  const Manifest m = src.manifest(key, true);
  sink.apply(m);
  const auto b1 = src.read(key, "imu", 0, 1 << 30, 100, 1 << 20);
  const auto b2 = src.read(key, "imu", b1.last, 1 << 30, 100, 1 << 20);
  EXPECT_EQ(sink.apply({{"P1", "S1", "imu", b1}})[0].rows_added, 100);
  EXPECT_EQ(sink.apply({{"P1", "S1", "imu", b1}})[0].rows_added, 0);
  // A batch overlapping the mark (the home resent from an older acknowledgement) adds only the rest.
  auto both = src.read(key, "imu", 0, 1 << 30, 200, 1 << 20);
  const auto r = sink.apply({{"P1", "S1", "imu", both}})[0];
  EXPECT_TRUE(r.stored);
  EXPECT_EQ(r.rows_added, 100);
  EXPECT_EQ(r.mark.rows, 200);
  EXPECT_EQ(sink.apply({{"P1", "S1", "imu", b2}})[0].rows_added, 0);
}

TEST(Replication, refuses_a_batch_after_a_gap_and_keeps_the_mark) {
  TempDir dir;
  const auto key = record_session(dir.path / "home.db", "S1");
  ReplicationSource src(dir.path / "home.db");
  ReplicationSink sink(dir.path / "hospital.db");
  sink.apply(src.manifest(key, true));
  const auto b1 = src.read(key, "imu", 0, 1 << 30, 50, 1 << 20);
  const auto b2 = src.read(key, "imu", b1.last, 1 << 30, 50, 1 << 20);
  const auto r = sink.apply({{"P1", "S1", "imu", b2}})[0];
  EXPECT_FALSE(r.stored);
  EXPECT_NE(r.error.find("was lost"), std::string::npos) << r.error;
  EXPECT_EQ(r.mark.cursor, 0);
  EXPECT_FALSE(sink.apply({{"P1", "S9", "imu", b1}})[0].stored);  // unknown session
}

TEST(Replication, resumes_from_its_disk_after_a_restart) {
  TempDir dir;
  const auto key = record_session(dir.path / "home.db", "S1");
  ReplicationSource src(dir.path / "home.db");
  {
    ReplicationSink sink(dir.path / "hospital.db");
    sink.apply(src.manifest(key, true));
    sink.apply({{"P1", "S1", "imu", src.read(key, "imu", 0, 1 << 30, 120, 1 << 20)}});
  }
  ReplicationSink again(dir.path / "hospital.db");
  const auto marks = again.marks("P1", "S1");
  bool found = false;
  for (const auto& m : marks)
    if (m.stream == "imu") {
      found = true;
      EXPECT_EQ(m.rows, 120);
    }
  EXPECT_TRUE(found);
  copy_all(src, again, key);
  EXPECT_EQ(again.apply(src.manifest(key, true)).verdict, ReplicationSink::Verdict::kComplete);
}

TEST(Replication, empties_a_stream_whose_checksum_differs_and_takes_it_again) {
  TempDir dir;
  const auto key = record_session(dir.path / "home.db", "S1");
  ReplicationSource src(dir.path / "home.db");
  ReplicationSink sink(dir.path / "hospital.db");
  copy_all(src, sink, key);
  {  // damage one value of the hospital's copy
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir.path / "hospital.db").c_str(), &db), SQLITE_OK);
    sqlite3_busy_timeout(db, 2000);
    ASSERT_EQ(
        sqlite3_exec(db, "UPDATE imu_samples SET fx = fx + 1 WHERE rowid = 10", nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(db);
  }
  const auto r = sink.apply(src.manifest(key, true));
  EXPECT_EQ(r.verdict, ReplicationSink::Verdict::kMismatch);
  ASSERT_EQ(r.resend.size(), 1u);
  EXPECT_EQ(r.resend[0], "imu");
  EXPECT_EQ(r.outstanding, 300);
  copy_all(src, sink, key);
  EXPECT_EQ(sink.apply(src.manifest(key, true)).verdict, ReplicationSink::Verdict::kComplete);
}

TEST(Replication, an_open_session_stays_catching_up_and_confirmed_sessions_are_not_offered) {
  TempDir dir;
  SessionWriter w(dir.path / "home.db");  // still recording: the session stays open
  const auto key = w.open_session(testing::meta("P1", "S1"));
  for (int i = 0; i < 100; ++i) w.append(key, testing::imu(static_cast<std::uint64_t>(i)));
  w.flush();
  ReplicationSource src(dir.path / "home.db");
  ReplicationSink sink(dir.path / "hospital.db");
  copy_all(src, sink, key);
  const Manifest open = src.manifest(key, true);
  EXPECT_FALSE(open.final);
  EXPECT_EQ(sink.apply(open).verdict, ReplicationSink::Verdict::kCatchingUp);
  EXPECT_EQ(src.unconfirmed(), std::vector<SessionKey>{key});
  src.confirm(key, open);
  EXPECT_TRUE(src.unconfirmed().empty());
}

TEST(Replication, row_encoding_rejects_damaged_bytes) {
  TempDir dir;
  const auto key = record_session(dir.path / "home.db", "S1", 40);
  ReplicationSource src(dir.path / "home.db");
  ReplicationSink sink(dir.path / "hospital.db");
  sink.apply(src.manifest(key, true));
  auto b = src.read(key, "imu", 0, 1 << 30, 40, 1 << 20);
  b.bytes.resize(b.bytes.size() / 2);
  const auto r = sink.apply({{"P1", "S1", "imu", b}})[0];
  EXPECT_FALSE(r.stored);
  EXPECT_NE(r.error.find("malformed"), std::string::npos) << r.error;
  EXPECT_THROW(decode_manifest(b.bytes.data(), b.bytes.size()), StoreError);
}

}  // namespace
}  // namespace armtrack::store

namespace armtrack::store {
namespace {

// Turns this build's file back into what schema `version` (1, 2 or 3) wrote: no link tables (4),
// the sessions CHECK without 'incomplete' (3), no elbow covariance columns (2).
void downgrade(const std::filesystem::path& file, int version) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  std::string sql = "DROP TABLE link_inbound; DROP TABLE link_sessions; DROP TABLE link_outbound;";
  if (version <= 2)
    sql +=
        "PRAGMA writable_schema=ON; UPDATE sqlite_master SET sql = replace(sql, ', ''incomplete''))', '))') "
        "WHERE name = 'sessions'; PRAGMA writable_schema=OFF;";
  for (int i = 0; version <= 1 && i < 9; ++i)
    sql += "ALTER TABLE arm_states DROP COLUMN ce" + std::to_string(i) + ";";
  sql += "PRAGMA user_version=" + std::to_string(version);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

int user_version(const Database& db) {
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db.handle(), "PRAGMA user_version", -1, &s, nullptr);
  const int v = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int(s, 0) : -1;
  sqlite3_finalize(s);
  return v;
}

TEST(Replication, stores_of_schema_1_2_and_3_open_and_are_migrated_with_their_sessions_kept) {
  for (int version = 1; version < kSchemaVersion; ++version) {
    SCOPED_TRACE("schema " + std::to_string(version));
    testing::TempDir dir;
    const auto file = dir.path / "old.db";
    record_session(file, "S1", 20);
    downgrade(file, version);
    {  // read only (a watcher): read as it is, no link tables and no error
      Database old(file, OpenOptions::watcher());
      EXPECT_EQ(user_version(old), version);
      EXPECT_TRUE(link_states(old).empty());
      EXPECT_EQ(old.arm_states(old.track(old.find_session("S1")->key, "live")->id).size(), 20u);
    }
    Database db(file);
    EXPECT_EQ(user_version(db), kSchemaVersion);
    EXPECT_EQ(sqlite3_exec(db.handle(), "SELECT * FROM link_inbound, link_sessions, link_outbound", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    const auto key = db.find_session("S1")->key;
    EXPECT_EQ(db.imu(key).size(), 20u);
    const auto arm = db.arm_states(db.track(key, "live")->id);
    ASSERT_EQ(arm.size(), 20u);
    EXPECT_EQ(arm[3].p_wrist_W, stored_precision(testing::arm_state(3)).p_wrist_W);
    EXPECT_EQ(
        sqlite3_exec(db.handle(), "UPDATE sessions SET status = 'incomplete'", nullptr, nullptr, nullptr),
        SQLITE_OK)
        << sqlite3_errmsg(db.handle());
    EXPECT_EQ(db.list_sessions().at(0).status, SessionStatus::kIncomplete);
    Database again(file);  // the current schema: opens as it is
    EXPECT_EQ(user_version(again), kSchemaVersion);
  }
}

}  // namespace
}  // namespace armtrack::store
