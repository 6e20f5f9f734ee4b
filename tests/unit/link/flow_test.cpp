// The backfill's delay-based window (LEDBAT, RFC 6817), with a clock the test moves.
#include <gtest/gtest.h>
#include <armtrack/link/flow.hpp>

namespace armtrack::link {
namespace {

using namespace std::chrono_literals;
using Clock = FlowWindow::Clock;

struct Wire {
  FlowWindow w;
  Clock::time_point now{};
  explicit Wire(FlowOptions o = {}) : w(o) {}
  // One batch of `bytes` sent and received after `rtt`.
  void batch(std::chrono::nanoseconds rtt, std::size_t bytes = 8 * 1024) {
    w.on_sent(bytes);
    now += 10ms;
    w.on_received(bytes, rtt, now);
  }
};

TEST(FlowWindow, grows_while_round_trips_stay_at_the_base_and_shrinks_under_a_standing_queue) {
  Wire r;
  for (int i = 0; i < 50; ++i) r.batch(80ms);
  const std::size_t grown = r.w.window();
  EXPECT_GT(grown, FlowOptions{}.initial_bytes);
  EXPECT_EQ(r.w.base_rtt(), 80ms);
  for (int i = 0; i < 50; ++i) r.batch(80ms + 90ms);  // a queue three times the target, on every batch
  EXPECT_LT(r.w.window(), grown);
  EXPECT_EQ(r.w.queueing(), 90ms);
  for (int i = 0; i < 200; ++i) r.batch(80ms + 200ms);
  EXPECT_EQ(r.w.window(), FlowOptions{}.min_bytes);  // never below its floor
}

TEST(FlowWindow, one_batch_held_up_by_a_retransmission_is_not_a_queue) {
  Wire r;
  for (int i = 0; i < 20; ++i) r.batch(80ms);
  const std::size_t before = r.w.window();
  // Every fourth batch waits a round trip more for a lost TCP segment (2 % loss hits a batch of
  // several segments that often): the window keeps growing.
  for (int i = 0; i < 40; ++i) r.batch(i % 4 == 3 ? 80ms + 120ms : 80ms);
  EXPECT_GT(r.w.window(), before);
  EXPECT_EQ(r.w.queueing(), 0ms);

  FlowOptions unfiltered;
  unfiltered.current_filter = 1;  // each round trip taken as it is: the same wire looks queued
  Wire u(unfiltered);
  for (int i = 0; i < 20; ++i) u.batch(80ms);
  for (int i = 0; i < 40; ++i) u.batch(i % 4 == 3 ? 80ms + 120ms : 80ms);
  EXPECT_LT(u.w.window(), r.w.window());
}

TEST(FlowWindow, sends_one_batch_whatever_the_window_and_starts_over_after_a_reset) {
  FlowOptions o;
  o.initial_bytes = 4096;
  FlowWindow w(o);
  EXPECT_TRUE(w.can_send(100 * 1024));  // nothing in flight: a batch larger than the window still goes
  w.on_sent(100 * 1024);
  EXPECT_FALSE(w.can_send(1));
  w.reset();
  EXPECT_EQ(w.in_flight(), 0u);
  EXPECT_EQ(w.window(), 4096u);
  EXPECT_TRUE(w.can_send(1));
}

}  // namespace
}  // namespace armtrack::link
