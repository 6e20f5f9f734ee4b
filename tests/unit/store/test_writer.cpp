// The recorder's writer: batches by commit interval, bounded memory, refuses what it cannot store.
#include <gtest/gtest.h>
#include <armtrack/store/session_writer.hpp>

#include "fixtures.hpp"

namespace armtrack::store {
namespace {
using namespace testing;

TEST(StoreWriter, commits_within_the_commit_interval_without_flush) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  WriterOptions opt;
  opt.commit_interval = std::chrono::milliseconds(50);
  SessionWriter w(file, opt);
  const auto key = w.open_session(meta("P01", "S1"));
  for (std::uint64_t i = 0; i < 100; ++i) w.append(key, imu(i));
  // A reader sees the rows once one interval (plus slack for a loaded machine) has passed.
  Database reader(file, OpenOptions{});
  std::size_t seen = 0;
  for (int k = 0; k < 100 && seen < 100; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    seen = reader.imu(key).size();
  }
  EXPECT_EQ(seen, 100u);
  const auto st = w.stats();
  EXPECT_EQ(st.committed, 100u);
  EXPECT_GE(st.commits, 1u);
  EXPECT_LE(st.max_commit_latency_ms, 1000.0);
}

// The fixed-lag track (issue #16): its own store track "lagged" with its lag in the settings, made with
// its first state (none without), and not the default track of exports ("" = a re-fusion, else live).
TEST(StoreWriter, lagged_states_go_into_their_own_track_with_their_lag) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  SessionKey with = 0, without = 0;
  {
    SessionWriter w(file);
    with = w.open_session(meta("P01", "S1"));
    without = w.open_session(meta("P02", "S2"));
    for (std::uint64_t i = 0; i < 50; ++i) {
      w.append(with, arm_state(i));
      w.append(without, arm_state(i));
      if (i >= 10) {
        EXPECT_TRUE(w.append_lagged(with, arm_state(i - 10), 0.4));
      }
    }
    w.close_session(with, kT0 + 50 * kImuPeriod);
    w.close_session(without, kT0 + 50 * kImuPeriod);
  }
  Database d(file, OpenOptions{});
  const auto lagged = d.track(with, "lagged");
  ASSERT_TRUE(lagged.has_value());
  EXPECT_EQ(lagged->settings, "lag_s=0.400");
  const auto rows = d.arm_states(lagged->id);
  ASSERT_EQ(rows.size(), 40u);
  EXPECT_EQ(rows.front().t_meas_ns, arm_state(0).t_meas_ns);
  EXPECT_EQ(d.arm_states(d.track(with, "live")->id).size(), 50u);
  EXPECT_EQ(d.track(with, "")->name, "live");
  EXPECT_FALSE(d.track(without, "lagged").has_value()) << "no lagged state, no lagged track";
}

TEST(StoreWriter, drops_newest_when_queue_is_full_and_counts_them) {
  TempDir dir;
  WriterOptions opt;
  opt.queue_capacity = 100;
  opt.commit_interval = std::chrono::milliseconds(10000);  // nothing drains during the burst
  SessionWriter w(dir.path / "s.db", opt);
  const auto key = w.open_session(meta("P01", "S1"));
  int accepted = 0;
  for (std::uint64_t i = 0; i < 250; ++i) accepted += w.append(key, imu(i)) ? 1 : 0;
  EXPECT_EQ(accepted, 100);
  w.flush();
  const auto st = w.stats();
  EXPECT_EQ(st.dropped, 150u);
  EXPECT_EQ(st.committed, 100u);
  EXPECT_EQ(st.queue_high_water, 100u);
}

TEST(StoreWriter, blocking_policy_keeps_every_sample_with_a_small_queue) {
  TempDir dir;
  WriterOptions opt;
  opt.queue_capacity = 64;
  opt.commit_interval = std::chrono::milliseconds(5);
  opt.overflow = OverflowPolicy::kBlock;
  SessionWriter w(dir.path / "s.db", opt);
  const auto key = w.open_session(meta("P01", "S1"));
  for (std::uint64_t i = 0; i < 2000; ++i) ASSERT_TRUE(w.append(key, imu(i)));
  w.flush();
  EXPECT_EQ(w.stats().committed, 2000u);
  EXPECT_LE(w.stats().queue_high_water, 64u);
}

TEST(StoreWriter, refuses_samples_of_closed_or_unknown_sessions) {
  TempDir dir;
  SessionWriter w(dir.path / "s.db");
  const auto key = w.open_session(meta("P01", "S1"));
  EXPECT_TRUE(w.append(key, imu(0)));
  w.close_session(key, kT0 + kImuPeriod);
  EXPECT_FALSE(w.append(key, imu(1)));
  EXPECT_FALSE(w.append(key + 99, imu(1)));
  w.flush();
  EXPECT_EQ(w.stats().dropped, 2u);
  EXPECT_FALSE(w.find_open("P01", "S1"));
}

TEST(StoreWriter, second_recorder_on_same_file_is_refused) {
  TempDir dir;
  SessionWriter first(dir.path / "s.db");
  try {
    SessionWriter second(dir.path / "s.db");
    FAIL() << "two recorders on one file";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("another recorder"), std::string::npos);
  }
}

TEST(StoreWriter, recorder_restart_mid_session_appends_to_the_same_session) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  SessionKey first_key = 0;
  {
    SessionWriter w(file);
    first_key = w.open_session(meta("P01", "S1"));
    for (std::uint64_t i = 0; i < 10; ++i) w.append(first_key, arm_state(i));
  }  // stopped before the session ended: interrupted
  {
    SessionWriter w(file);
    const auto key = w.open_session(meta("P01", "S1"));  // SessionInfo is durable: re-delivered
    EXPECT_EQ(key, first_key);
    for (std::uint64_t i = 10; i < 20; ++i) w.append(key, arm_state(i));
    w.close_session(key, kT0 + 20 * kImuPeriod);
  }
  Database db(file);
  const auto s = db.list_sessions();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].status, SessionStatus::kComplete);
  EXPECT_EQ(db.arm_states(db.track(s[0].key)->id).size(), 20u);
}

TEST(StoreWriter, many_sessions_interleaved_stay_apart) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  {
    SessionWriter w(file);
    std::vector<SessionKey> keys;
    for (char p = '0'; p < '5'; ++p) keys.push_back(w.open_session(meta(std::string("P") + p, "S")));
    for (std::uint64_t i = 0; i < 100; ++i)
      for (std::size_t p = 0; p < keys.size(); ++p)
        if (i < 20 * (p + 1)) w.append(keys[p], imu(i));
  }
  Database db(file);
  const auto s = db.list_sessions();
  ASSERT_EQ(s.size(), 5u);
  for (std::size_t p = 0; p < 5; ++p) EXPECT_EQ(db.imu(s[p].key).size(), 20 * (p + 1));
}

TEST(StoreWriter, sessions_opened_while_the_writer_commits_keep_the_file_intact) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  {
    WriterOptions wo;
    wo.overflow = OverflowPolicy::kBlock;
    SessionWriter w(file, wo);
    for (int k = 0; k < 24; ++k) {
      const std::int64_t t0 = kT0 + k * 100'000'000'000LL;
      std::string id = "S";
      id += std::to_string(k);
      const auto key = w.open_session(meta("P1", id, t0));
      for (std::uint64_t i = 0; i < 2000; ++i) {
        w.append(key, imu(i, t0));
        w.append(key, arm_state(i, t0));
      }
      w.close_session(key, t0 + 2000 * kImuPeriod);
    }
  }
  OpenOptions o;
  o.check = IntegrityCheck::kFull;
  Database db(file, o);  // throws StoreError naming the damage if the file is corrupt
  EXPECT_EQ(db.list_sessions().size(), 24u);
}

TEST(StoreWriter, a_session_that_lost_samples_closes_incomplete) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  WriterOptions o;
  o.queue_capacity = 10;
  o.commit_interval = std::chrono::milliseconds(10000);  // nothing is written before flush()
  std::uint64_t taken = 0;
  {
    SessionWriter w(file, o);
    const auto full = w.open_session(meta("P1", "lossy"));
    const auto whole = w.open_session(meta("P2", "whole"));
    for (std::uint64_t i = 0; i < 30; ++i) taken += w.append(full, imu(i)) ? 1 : 0;
    w.flush();
    w.append(whole, imu(0));
    w.close_session(full, kT0 + 30 * kImuPeriod);
    w.close_session(whole, kT0 + kImuPeriod);
    EXPECT_EQ(w.stats().dropped, 30u - taken);
  }
  EXPECT_EQ(taken, 10u);
  Database db(file);
  const auto s = db.list_sessions();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].meta.patient_id == "P1" ? s[0].status : s[1].status, SessionStatus::kIncomplete);
  EXPECT_EQ(s[0].meta.patient_id == "P2" ? s[0].status : s[1].status, SessionStatus::kComplete);
}

TEST(StoreDatabase, a_version_2_store_is_migrated_to_the_current_version) {
  TempDir dir;
  const auto file = dir.path / "s.db";
  {
    SessionWriter w(file);
    const auto key = w.open_session(meta("P1", "old"));
    w.append(key, imu(0));
    w.close_session(key, kT0 + kImuPeriod);
  }
  {
    // Turn it back into what version 2 wrote: the narrower CHECK and user_version 2.
    Database db(file);
    db.exec("PRAGMA writable_schema=ON");
    db.exec(
        "UPDATE sqlite_master SET sql = replace(sql, ', ''incomplete''))', '))') WHERE name = 'sessions'");
    db.exec("PRAGMA user_version=2");
  }
  Database db(file);
  EXPECT_EQ(db.list_sessions().size(), 1u);
  db.exec("UPDATE sessions SET status = 'incomplete'");  // refused by version 2's CHECK
  EXPECT_EQ(db.list_sessions()[0].status, SessionStatus::kIncomplete);
  Database again(file);  // the current schema now: opens as it is
  EXPECT_EQ(again.list_sessions()[0].status, SessionStatus::kIncomplete);
}

}  // namespace
}  // namespace armtrack::store
