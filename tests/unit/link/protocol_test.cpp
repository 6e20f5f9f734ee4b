// The store-and-forward protocol without a network: the home's Forwarder and the hospital's Inbox
// exchange LinkBatch and LinkAck samples through a test "wire" that can lose, repeat and cut them.
#include <gtest/gtest.h>
#include <armtrack/link/forwarder.hpp>
#include <armtrack/link/inbox.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/link/rate_limit.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/store/session_writer.hpp>

#include <cstdio>
#include <functional>
#include <random>

#include "../store/fixtures.hpp"

namespace armtrack::link {
namespace {
using store::testing::TempDir;
using Clock = std::chrono::steady_clock;

// A home store with `sessions` closed sessions of `n` samples each (IMU, arm states, detections).
void record(const std::filesystem::path& db, int sessions, int n) {
  store::SessionWriter w(db);
  for (int k = 0; k < sessions; ++k) {
    const std::int64_t t0 = store::testing::kT0 + k * 1'000'000'000'000;
    const auto key =
        w.open_session(store::testing::meta("P1", std::string(1, 'S').append(std::to_string(k)), t0));
    for (int i = 0; i < n; ++i) {
      w.append(key, store::testing::imu(static_cast<std::uint64_t>(i), t0));
      w.append(key, store::testing::arm_state(static_cast<std::uint64_t>(i), t0));
      if (i % 4 == 0) w.append(key, store::testing::detection(static_cast<std::uint64_t>(i / 4), t0));
    }
    w.close_session(key, t0 + n * store::testing::kImuPeriod);
  }
  w.flush();
}

// Runs the exchange for `rounds` rounds of 20 ms of simulated time; `drop` decides per sample whether
// the wire loses it. Returns the rounds it took until the forwarder had nothing pending.
int exchange(Forwarder& fwd, Inbox& inbox, int rounds, const std::function<bool()>& drop) {
  Clock::time_point now = Clock::now();
  armtrack_msg_LinkAck hello{};
  hello.state = armtrack_msg_LINK_ACK_HELLO;
  hello.epoch = inbox.epoch();
  for (int r = 0; r < rounds; ++r) {
    now += std::chrono::milliseconds(20);
    if (r % 50 == 0) fwd.on_ack(hello, now);
    for (const auto& o : fwd.next(now)) {
      if (drop()) continue;
      const auto receipt = inbox.receive("P1", to_sample("P1", o));
      if (!drop()) fwd.on_ack(receipt, now + std::chrono::milliseconds(5));
    }
    for (const auto& a : inbox.commit())
      if (!drop()) fwd.on_ack(a, now + std::chrono::milliseconds(10));
    if (fwd.stats().sessions_pending == 0 && r > 0) return r;
  }
  return -1;
}

std::int64_t imu_rows(const std::filesystem::path& db, const std::string& session) {
  store::Database d(db, store::OpenOptions::watcher());
  const auto s = d.find_session(session);
  return s ? static_cast<std::int64_t>(d.imu(s->key).size()) : -1;
}

TEST(LinkProtocol, completes_every_session_and_confirms_it_at_home) {
  TempDir dir;
  record(dir.path / "home.db", 3, 500);
  Forwarder fwd(dir.path / "home.db", "P1");
  Inbox inbox(dir.path / "hospital.db", 11);
  EXPECT_GT(exchange(fwd, inbox, 2000, [] { return false; }), 0);
  for (const char* s : {"S0", "S1", "S2"}) EXPECT_EQ(imu_rows(dir.path / "hospital.db", s), 500) << s;
  EXPECT_EQ(fwd.stats().sessions_completed, 3u);
  EXPECT_EQ(inbox.patients().at("P1").sessions_completed, 3u);
  EXPECT_EQ(inbox.patients().at("P1").outstanding, 0);
  // The home remembers: a new forwarder has nothing to offer.
  Forwarder again(dir.path / "home.db", "P1");
  armtrack_msg_LinkAck hello{};
  hello.state = armtrack_msg_LINK_ACK_HELLO;
  hello.epoch = 11;
  again.on_ack(hello, Clock::now());
  again.next(Clock::now());
  EXPECT_EQ(again.stats().sessions_pending, 0u);
}

TEST(LinkProtocol, loses_nothing_on_a_wire_that_drops_a_tenth_of_everything) {
  TempDir dir;
  record(dir.path / "home.db", 2, 800);
  ForwarderOptions o;
  o.retransmit_after = std::chrono::milliseconds(300);
  o.batch_rows = 100;  // many batches, many chances to lose one
  Forwarder fwd(dir.path / "home.db", "P1", o);
  Inbox inbox(dir.path / "hospital.db", 5);
  std::mt19937 rng(7);
  std::bernoulli_distribution lose(0.1);
  EXPECT_GT(exchange(fwd, inbox, 20000, [&] { return lose(rng); }), 0);
  EXPECT_EQ(imu_rows(dir.path / "hospital.db", "S0"), 800);
  EXPECT_EQ(imu_rows(dir.path / "hospital.db", "S1"), 800);
  EXPECT_GT(fwd.stats().go_backs, 0u);
}

// The hospital drops what is over a patient's backfill limit (HospitalLink's RateLimit, 2 s of
// burst), and says the limit in its hello: the home paces to it and loses (almost) nothing to it.
// Told nothing, the home loses batches to the limit and waits out retransmit timeouts.
struct Limited {
  int rounds = -1;
  std::uint64_t refused = 0, go_backs = 0;
};
Limited exchange_limited(const std::filesystem::path& dir, double limit_bytes_s, bool told) {
  record(dir / "home.db", 1, 3000);
  Forwarder fwd(dir / "home.db", "P1");
  Inbox inbox(dir / "hospital.db", 9);
  RateLimit limit(limit_bytes_s, 2 * limit_bytes_s);
  Clock::time_point now = Clock::now();
  const std::int64_t t0 = 1'000'000'000;
  armtrack_msg_LinkAck hello{};
  hello.state = armtrack_msg_LINK_ACK_HELLO;
  hello.epoch = inbox.epoch();
  hello.rows = told ? static_cast<std::uint64_t>(limit_bytes_s) : 0;
  Limited out;
  for (int r = 0; r < 20000 && out.rounds < 0; ++r) {
    now += std::chrono::milliseconds(20);
    const std::int64_t t = t0 + r * 20'000'000LL;
    if (r % 50 == 0) fwd.on_ack(hello, now);
    for (const auto& o : fwd.next(now)) {
      const auto sample = to_sample("P1", o);
      if (!limit.take(static_cast<double>(sample.payload._length), t)) continue;
      fwd.on_ack(inbox.receive("P1", sample), now + std::chrono::milliseconds(5));
    }
    for (const auto& a : inbox.commit()) fwd.on_ack(a, now + std::chrono::milliseconds(10));
    if (fwd.stats().sessions_pending == 0 && r > 0) out.rounds = r;
  }
  out.refused = limit.refused();
  out.go_backs = fwd.stats().go_backs;
  EXPECT_EQ(imu_rows(dir / "hospital.db", "S0"), 3000);
  return out;
}

TEST(LinkProtocol, a_home_told_its_limit_paces_to_it_instead_of_losing_batches_to_it) {
  TempDir paced_dir, blind_dir;
  const double limit = 20'000;  // payload bytes a second
  const Limited paced = exchange_limited(paced_dir.path, limit, true);
  const Limited blind = exchange_limited(blind_dir.path, limit, false);
  std::printf(
      "# backfill limit %.0f B/s: paced %.1f s (%llu batches over the limit), untold %.1f s (%llu over, %llu "
      "go-backs)\n",
      limit, paced.rounds * 0.02, static_cast<unsigned long long>(paced.refused), blind.rounds * 0.02,
      static_cast<unsigned long long>(blind.refused), static_cast<unsigned long long>(blind.go_backs));
  ASSERT_GT(paced.rounds, 0);
  ASSERT_GT(blind.rounds, 0);
  EXPECT_EQ(paced.go_backs, 0u);
  EXPECT_LE(paced.refused, 2u);
  EXPECT_GT(blind.refused, 0u);
  EXPECT_LT(paced.rounds, blind.rounds);
}

TEST(LinkProtocol, a_restarted_hospital_resumes_from_its_disk) {
  TempDir dir;
  record(dir.path / "home.db", 1, 3000);
  ForwarderOptions o;
  o.batch_rows = 100;
  o.flow.initial_bytes = o.flow.min_bytes = o.flow.max_bytes = 4096;  // a batch or two per round
  Forwarder fwd(dir.path / "home.db", "P1", o);
  {
    Inbox first(dir.path / "hospital.db", 1);
    EXPECT_EQ(exchange(fwd, first, 12, [] { return false; }), -1);  // stopped part-way
  }
  const auto part = imu_rows(dir.path / "hospital.db", "S0");
  EXPECT_GT(part, 0);
  EXPECT_LT(part, 3000);
  Inbox second(dir.path / "hospital.db", 2);  // a new epoch
  EXPECT_GT(exchange(fwd, second, 3000, [] { return false; }), 0);
  EXPECT_EQ(imu_rows(dir.path / "hospital.db", "S0"), 3000);
  EXPECT_LT(fwd.stats().rows_sent, 3u * 3000 + 3000u);  // resumed, not sent again from the start
}

}  // namespace
}  // namespace armtrack::link
