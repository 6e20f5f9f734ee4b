// The live hub and its event stream, fed by hand (no DDS).
#include <gtest/gtest.h>

#include "app_fixture.hpp"
#include "live_stream.hpp"

namespace armtrack::portal::testing {
namespace {

using detail::LiveStream;
using detail::parse_event_id;
using detail::StreamCursor;

LiveSample sample(const std::string& patient, std::uint64_t seq, std::int64_t t,
                  LiveTrack track = LiveTrack::kCausal) {
  LiveSample s;
  s.patient = patient;
  s.session = "SES1";
  s.track = track;
  s.seq = seq;
  s.t_meas_ns = s.t_recv_ns = t;
  s.flexion_deg = 40.0 + 0.1 * static_cast<double>(seq);
  s.wrist = {0.1, 0.4, 1.2};
  return s;
}

std::vector<std::uint64_t> ids_in(const std::string& text) {
  std::vector<std::uint64_t> seqs;
  for (std::size_t at = 0; (at = text.find("id: SES1/", at)) != std::string::npos; ++at)
    seqs.push_back(std::stoull(text.substr(at + 11, text.find('\n', at) - at - 11)));
  return seqs;
}

TEST(LiveHub, keeps_a_ring_and_reads_after_a_sequence_number) {
  LiveOptions o;
  o.ring = 100;
  LiveHub hub(o);
  for (std::uint64_t i = 1; i <= 250; ++i)
    hub.on_sample(sample("P1", i, static_cast<std::int64_t>(i) * 10'000'000));
  std::uint64_t missed = 0;
  auto got = hub.read("P1", LiveTrack::kCausal, "SES1", 200, 1000, &missed);
  ASSERT_EQ(got.size(), 50u);
  EXPECT_EQ(got.front().seq, 201u);
  EXPECT_EQ(missed, 0u);
  got = hub.read("P1", LiveTrack::kCausal, "SES1", 100, 1000, &missed);
  EXPECT_EQ(got.front().seq, 151u);  // the ring starts there
  EXPECT_EQ(missed, 50u);
  EXPECT_TRUE(hub.read("P1", LiveTrack::kCausal, "OTHER", 0, 1000, &missed).empty());
}

TEST(LiveHub, is_offline_a_second_after_the_last_state) {
  LiveHub hub;
  const std::int64_t t = 5'000'000'000;
  hub.on_sample(sample("P1", 1, t));
  EXPECT_TRUE(hub.status("P1", t + 500'000'000).online);
  const auto s = hub.status("P1", t + 1'500'000'000);
  EXPECT_FALSE(s.online);
  EXPECT_EQ(s.offline_since_ns, t);
  hub.on_liveliness("P1", LiveTrack::kCausal, false);
  EXPECT_FALSE(hub.status("P1", t + 1).online);
}

TEST(LiveHub, shows_the_lagged_track_while_it_is_fresh) {
  LiveHub hub;
  hub.on_sample(sample("P1", 1, 1'000'000'000));
  EXPECT_EQ(hub.preferred("P1", 1'000'000'000), LiveTrack::kCausal);
  hub.on_sample(sample("P1", 1, 1'000'000'000, LiveTrack::kLagged));
  EXPECT_EQ(hub.preferred("P1", 1'500'000'000), LiveTrack::kLagged);
  EXPECT_EQ(hub.preferred("P1", 2'100'000'000), LiveTrack::kCausal);  // the lagged one stopped
}

TEST(LiveHub, wakes_only_the_patients_watchers) {
  LiveHub hub;
  int p1 = 0, p2 = 0;
  const int w1 = hub.watch("P1", [&] { ++p1; });
  hub.watch("P2", [&] { ++p2; });
  hub.on_sample(sample("P1", 1, 1));
  hub.on_sample(sample("P1", 2, 2));
  EXPECT_EQ(p1, 2);
  EXPECT_EQ(p2, 0);
  hub.unwatch(w1);
  hub.on_sample(sample("P1", 3, 3));
  EXPECT_EQ(p1, 2);
}

TEST(LiveStream, event_ids_round_trip) {
  const auto c = parse_event_id("SES1/l/42");
  EXPECT_TRUE(c.valid);
  EXPECT_EQ(c.session, "SES1");
  EXPECT_EQ(c.track, LiveTrack::kLagged);
  EXPECT_EQ(c.after_seq, 42u);
  for (const char* bad :
       {"", "SES1", "SES1/x/1", "SES1/c/", "SES1/c/1a", "/c/1", "SES1/c/99999999999999999999"})
    EXPECT_FALSE(parse_event_id(bad).valid) << bad;
}

class StreamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    id = f.add_account("ann", Role::kClinician, {"P1"});
    c.login("ann");
    token_hash = sha256_hex(c.cookies.at(kSessionCookie));
  }
  void feed(std::uint64_t from, std::uint64_t to) {
    for (std::uint64_t i = from; i <= to; ++i) f.hub().on_sample(sample("P1", i, f.now()));
  }
  AppFixture f;
  Client c{f.app()};
  std::int64_t id = 0;
  std::string token_hash;
};

TEST_F(StreamTest, sends_each_state_with_its_id_and_a_status) {
  feed(1, 5);
  LiveStream s(f.app(), "P1", id, token_hash, {});
  int woken = 0;
  s.start([&] { ++woken; });
  const auto first = s.poll();
  EXPECT_NE(first.find("retry: 500"), std::string::npos);
  EXPECT_NE(first.find("event: reset"), std::string::npos);
  EXPECT_NE(first.find("event: status"), std::string::npos);
  EXPECT_EQ(ids_in(first), std::vector<std::uint64_t>({5}));  // a new viewer starts at the newest
  feed(6, 8);
  EXPECT_EQ(woken, 3);
  const auto next = s.poll();
  EXPECT_EQ(ids_in(next), std::vector<std::uint64_t>({6, 7, 8}));
  EXPECT_NE(next.find("\"flexion\":40.80"), std::string::npos);
  EXPECT_EQ(next.find("event: status"), std::string::npos);  // at most once a second
  s.stop();
}

TEST_F(StreamTest, resumes_after_the_last_event_id_without_a_gap) {
  feed(1, 50);
  LiveStream s(f.app(), "P1", id, token_hash, parse_event_id("SES1/c/20"));
  s.start([] {});
  const auto out = s.poll();
  const auto seqs = ids_in(out);
  ASSERT_EQ(seqs.size(), 30u);
  EXPECT_EQ(seqs.front(), 21u);
  EXPECT_EQ(seqs.back(), 50u);
  EXPECT_EQ(out.find("event: gap"), std::string::npos);
  EXPECT_EQ(out.find("event: reset"), std::string::npos);
  s.stop();
}

TEST_F(StreamTest, ends_when_the_sign_in_ends) {
  feed(1, 2);
  LiveStream s(f.app(), "P1", id, token_hash, {});
  s.start([] {});
  s.poll();
  c.get("/account");
  ASSERT_EQ(c.post("/logout", "").status, 303);
  f.advance(std::chrono::seconds(6));
  const auto out = s.poll();
  EXPECT_NE(out.find("event: end"), std::string::npos);
  EXPECT_TRUE(s.finished());
  s.stop();
}

TEST_F(StreamTest, ends_when_the_patient_is_unassigned) {
  feed(1, 2);
  LiveStream s(f.app(), "P1", id, token_hash, {});
  s.start([] {});
  s.poll();
  f.index().unassign(id, "P1");
  f.advance(std::chrono::seconds(6));
  EXPECT_NE(s.poll().find("event: end"), std::string::npos);
  s.stop();
}

TEST_F(StreamTest, the_event_stream_route_needs_an_assignment) {
  feed(1, 2);
  const auto r = c.get("/patients/P1/live/events");
  EXPECT_EQ(r.status, 200);
  ASSERT_TRUE(r.stream);
  EXPECT_EQ(*r.header("Content-Type"), "text/event-stream");
  EXPECT_EQ(c.get("/patients/P2/live/events").status, 404);
}

}  // namespace
}  // namespace armtrack::portal::testing
