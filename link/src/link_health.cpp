#include <armtrack/dds/clock.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/qos/link_profiles.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace armtrack::link {

armtrack_msg_LinkBatch to_sample(const std::string& patient, const Outgoing& o) {
  armtrack_msg_LinkBatch b{};
  live::set_text(b.patient_id, patient);
  live::set_text(b.session_id, o.session_id);
  live::set_text(b.stream, o.stream);
  b.kind = o.kind;
  b.batch_id = o.batch_id;
  b.after = o.after;
  b.last = o.last;
  b.rows = o.rows;
  b.codec = o.codec;
  b.raw_size = o.raw_size;
  b.t_sent_ns = dds::now_ns();
  b.payload._buffer = const_cast<std::uint8_t*>(o.payload.data());  // dds_write only reads it
  b.payload._length = static_cast<std::uint32_t>(o.payload.size());
  b.payload._maximum = b.payload._length;
  b.payload._release = false;
  return b;
}

void DelayHistogram::add(std::int64_t delay_ns) {
  const std::int64_t ms = std::max<std::int64_t>(0, delay_ns / 1'000'000);
  ++bins_[static_cast<std::size_t>(std::min<std::int64_t>(ms, kBins - 1))];
  ++count_;
  max_ = std::max(max_, delay_ns);
}

double DelayHistogram::percentile(double p) const {
  if (count_ == 0) return 0.0;
  const auto rank =
      static_cast<std::uint64_t>(std::ceil(std::clamp(p, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(i + 1) * 1e6;
  }
  return static_cast<double>(max_);
}

std::string clock_text(std::int64_t t_ns) {
  const std::time_t s = static_cast<std::time_t>(t_ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%H:%M:%S UTC", &tm);
  return b;
}

namespace {

std::string seconds_since(std::int64_t since, std::int64_t now) {
  return std::to_string((now - since) / 1'000'000'000) + " s";
}

armtrack_msg_NodeHealth link_entry(const std::string& patient, const HomeLinkStatus& st, std::int64_t now) {
  live::StreamStats s;
  s.samples = st.forward.rows_sent;
  s.alive = st.online;
  s.matched = st.online ? 1 : 0;
  s.samples_lost = st.live_dropped;
  s.rate.reset(now);
  std::string status;
  std::uint32_t alarms = 0;
  if (!st.online) {
    alarms |= live::kAlarmInputMissing;
    status = "offline since " + clock_text(st.since_ns) + " (" + seconds_since(st.since_ns, now) +
             "): recording goes on, sent when the hospital is back";
  } else if (st.forward.sessions_pending > 0) {
    status = "online; " + std::to_string(st.forward.outstanding) + " samples to send (" +
             std::to_string(st.forward.sessions_pending) + " session" +
             (st.forward.sessions_pending == 1 ? "" : "s") + ")";
  } else {
    status = "online; the hospital has every session";
  }
  auto h = live::make_health("home-link", kLinkTopic, patient, false, s, now, alarms, status);
  h.link_outstanding = static_cast<std::uint64_t>(st.forward.outstanding);
  return h;
}

}  // namespace

std::vector<armtrack_msg_NodeHealth> home_health(const std::string& patient, live::StreamStats& arm,
                                                 const HomeLinkStatus& st, const std::string& db,
                                                 std::int64_t now) {
  std::vector<armtrack_msg_NodeHealth> out;
  out.push_back(live::make_health(
      "home-link", qos::profile(qos::Stream::kArmState).topic, patient, true, arm, now,
      arm.alive ? 0 : live::kAlarmInputMissing,
      arm.alive ? "the fusion node's ArmState arrives" : "no ArmState: is the fusion node running?"));
  out.push_back(link_entry(patient, st, now));
  live::StreamStats rec;
  rec.alive = st.recorder_running;
  rec.rate.reset(now);
  out.push_back(live::make_health(
      "home-link", "armtrack/store", patient, false, rec, now, st.recorder_running ? 0 : live::kAlarmErrors,
      st.recorder_running ? "the recorder writes into " + db
                          : "the recorder is not running: nothing new is stored"));
  return out;
}

LinkMonitor::LinkMonitor(std::string patient, Options o) : patient_(std::move(patient)), o_(o) {
  arm_.expected_rate_hz = qos::kLiveArmRateHz;
}

void LinkMonitor::on_heard(std::int64_t now) { last_heard_ = std::max(last_heard_, now); }

void LinkMonitor::on_live_arm(std::int64_t t_meas_ns, std::int64_t now) {
  on_heard(now);
  if (arm_.samples == 0) arm_.rate.reset(now);
  ++arm_.samples;
  arm_.rate.tick();
  arm_.latency_us.add(static_cast<double>(now - t_meas_ns) * 1e-3);
}

void LinkMonitor::on_home_health(const std::string& node, std::int64_t now) {
  on_heard(now);
  nodes_[node] = now;
}

LinkMonitor::State LinkMonitor::state(std::int64_t now) const {
  if (last_heard_ == 0) return State::kNeverSeen;
  if (now - last_heard_ > static_cast<std::int64_t>(o_.offline_after_s * 1e9)) return State::kOffline;
  return copy_.outstanding > o_.catching_up_rows ? State::kCatchingUp : State::kConnected;
}

std::vector<std::string> LinkMonitor::silent_nodes(std::int64_t now) const {
  std::vector<std::string> out;
  for (const auto& [node, t] : nodes_)
    if (now - t > static_cast<std::int64_t>(o_.node_silent_s * 1e9)) out.push_back(node);
  return out;
}

std::string LinkMonitor::status(std::int64_t now) const {
  char b[160];
  switch (state(now)) {
    case State::kNeverSeen:
      return "not heard from yet (the home connects when it runs)";
    case State::kOffline: {
      const std::int64_t since = last_heard_;
      return "offline since " + clock_text(since) + " (" + seconds_since(since, now) + "); " +
             std::to_string(copy_.outstanding) + " samples known outstanding";
    }
    case State::kCatchingUp:
      std::snprintf(b, sizeof b, "catching up: %lld samples outstanding (%zu session%s)",
                    static_cast<long long>(copy_.outstanding), copy_.sessions_catching_up,
                    copy_.sessions_catching_up == 1 ? "" : "s");
      break;
    case State::kConnected:
      std::snprintf(b, sizeof b, "connected; live %.1f Hz, delay p50 %.0f ms p99 %.0f ms", last_rate_,
                    last_p50_ * 1e-3, last_p99_ * 1e-3);
      break;
  }
  std::string s = b;
  for (const auto& n : silent_nodes(now)) s += "; home node " + n + " silent";
  return s;
}

armtrack_msg_NodeHealth LinkMonitor::health(std::int64_t now) {
  const State st = state(now);
  std::uint32_t alarms = 0;
  if (st == State::kOffline || st == State::kNeverSeen) alarms |= live::kAlarmInputMissing;
  if (st == State::kCatchingUp) alarms |= kAlarmCatchingUp;
  if (refusals_ > 0) alarms |= live::kAlarmErrors;
  if (st != State::kOffline && !silent_nodes(now).empty()) alarms |= kAlarmHomeNodeSilent;
  arm_.alive = st == State::kConnected || st == State::kCatchingUp;
  arm_.matched = arm_.alive ? 1 : 0;
  last_rate_ = arm_.rate.rate(now);
  const bool have = arm_.latency_us.count() > 0;
  last_p50_ = have ? arm_.latency_us.percentile(0.5) : 0.0;
  last_p99_ = have ? arm_.latency_us.percentile(0.99) : 0.0;
  const std::string words = status(now);
  auto h = live::make_health("link", kLinkTopic, patient_, true, arm_, now, alarms, words);
  h.link_outstanding = static_cast<std::uint64_t>(std::max<std::int64_t>(0, copy_.outstanding));
  h.samples_rejected = refusals_;
  return h;
}

const char* to_string(LinkMonitor::State s) {
  switch (s) {
    case LinkMonitor::State::kNeverSeen:
      return "never seen";
    case LinkMonitor::State::kConnected:
      return "connected";
    case LinkMonitor::State::kCatchingUp:
      return "catching up";
    case LinkMonitor::State::kOffline:
      return "offline";
  }
  return "?";
}

}  // namespace armtrack::link
