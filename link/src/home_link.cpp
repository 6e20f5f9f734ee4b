#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/link/home_link.hpp>
#include <armtrack/link/link_health.hpp>
#include <armtrack/link/tcp_nodelay.hpp>
#include <armtrack/qos/link_profiles.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/store/database.hpp>

#include <cstdio>
#include <filesystem>

namespace armtrack::link {

using namespace std::chrono_literals;

namespace {

/// A live sample older than this is not sent (it waited out an outage in the queue).
constexpr std::int64_t kLiveMaxAgeNs = 1'000'000'000;

/// Marks a thread as inside a WAN write, for the watchdog.
struct WriteWatch {
  std::atomic<std::int64_t>& started;
  explicit WriteWatch(std::atomic<std::int64_t>& s) : started(s) { started = dds::now_ns(); }
  ~WriteWatch() { started = 0; }
};

template <class T>
dds::Topic<T> wan_topic(const dds::Participant& p, qos::LinkStream s) {
  const auto q = qos::link_topic_qos(s);
  return dds::Topic<T>(p, qos::link_profile(s).topic, &q);
}

}  // namespace

struct HomeLink::Local {
  dds::Participant p;
  dds::Subscriber sub;
  dds::Publisher pub;
  dds::Topic<armtrack_msg_ArmState> t_arm;
  dds::Topic<armtrack_msg_NodeHealth> t_health;
  dds::Topic<armtrack_msg_SessionInfo> t_info;
  dds::Reader<armtrack_msg_ArmState> arm;
  dds::Reader<armtrack_msg_NodeHealth> health;
  dds::Reader<armtrack_msg_SessionInfo> info;
  dds::Writer<armtrack_msg_NodeHealth> own_health;
  dds::WaitSet ws;
  dds::ReadCondition c_arm, c_health, c_info;
  std::vector<dds::Sample<armtrack_msg_ArmState>> arm_buf;
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> health_buf;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> info_buf;

  explicit Local(const std::string& partition)
      : sub(p, qos::partition_qos(partition)),
        pub(p, qos::partition_qos(partition)),
        t_arm(qos::make_topic<armtrack_msg_ArmState>(p)),
        t_health(qos::make_topic<armtrack_msg_NodeHealth>(p)),
        t_info(qos::make_topic<armtrack_msg_SessionInfo>(p)),
        arm(qos::make_reader(sub, t_arm)),
        health(qos::make_reader(sub, t_health)),
        info(qos::make_reader(sub, t_info)),
        own_health(qos::make_writer(pub, t_health)),
        ws(p),
        c_arm(arm),
        c_health(health),
        c_info(info) {
    ws.attach(c_arm, 1);
    ws.attach(c_health, 2);
    ws.attach(c_info, 3);
  }
};

struct HomeLink::Wan {
  dds::Domain domain;
  dds::Participant p;
  dds::Publisher pub;
  dds::Subscriber sub;
  dds::Topic<armtrack_msg_LinkBatch> t_batch;
  dds::Topic<armtrack_msg_LinkAck> t_ack;
  dds::Topic<armtrack_msg_ArmState> t_arm;
  dds::Topic<armtrack_msg_NodeHealth> t_health;
  dds::Topic<armtrack_msg_SessionInfo> t_info;
  dds::Writer<armtrack_msg_LinkBatch> batch;
  dds::Reader<armtrack_msg_LinkAck> ack;
  dds::Writer<armtrack_msg_ArmState> arm;
  dds::Writer<armtrack_msg_NodeHealth> health;
  dds::Writer<armtrack_msg_SessionInfo> info;
  dds::WaitSet ws;
  dds::ReadCondition c_ack;

  Wan(const HomeLinkOptions& o, const std::string& partition)
      : domain(static_cast<dds_domainid_t>(o.wan.domain),
               home_domain_xml(o.wan, o.hospital_host, static_cast<int>(o.hospital_port))),
        p(static_cast<dds_domainid_t>(o.wan.domain)),
        pub(p, qos::partition_qos(partition)),
        sub(p, qos::partition_qos(partition)),
        t_batch(wan_topic<armtrack_msg_LinkBatch>(p, qos::LinkStream::kBatch)),
        t_ack(wan_topic<armtrack_msg_LinkAck>(p, qos::LinkStream::kAck)),
        t_arm(wan_topic<armtrack_msg_ArmState>(p, qos::LinkStream::kArmState)),
        t_health(wan_topic<armtrack_msg_NodeHealth>(p, qos::LinkStream::kHealth)),
        t_info(wan_topic<armtrack_msg_SessionInfo>(p, qos::LinkStream::kSession)),
        batch(pub, t_batch, qos::link_writer_qos(qos::LinkStream::kBatch)),
        ack(sub, t_ack, qos::link_reader_qos(qos::LinkStream::kAck)),
        arm(pub, t_arm, qos::link_writer_qos(qos::LinkStream::kArmState)),
        health(pub, t_health, qos::link_writer_qos(qos::LinkStream::kHealth)),
        info(pub, t_info, qos::link_writer_qos(qos::LinkStream::kSession)),
        ws(p),
        c_ack(ack) {
    ws.attach(c_ack, 1);
  }
};

HomeLink::HomeLink(HomeLinkOptions o, Log log) : o_(std::move(o)), log_(std::move(log)) {
  const std::string partition = qos::patient_partition(o_.patient);
  local_ = std::make_unique<Local>(partition);
  wan_ = std::make_unique<Wan>(o_, o_.wan_partition.empty() ? partition : o_.wan_partition);
  since_ns_ = dds::now_ns();
  arm_stats_.expected_rate_hz = qos::profile(qos::Stream::kArmState).nominal_rate_hz;
  arm_stats_.rate.reset(since_ns_);
  sender_ = std::thread([this] { send_live(); });
  forwarder_thread_ = std::thread([this] { forward(); });
}

HomeLink::~HomeLink() {
  stop_ = true;
  if (sender_.joinable()) sender_.join();
  if (forwarder_thread_.joinable()) forwarder_thread_.join();
}

void HomeLink::send_live() {
  while (!stop_) {
    auto item = live_.pop(50ms);
    if (!item) continue;
    const std::int64_t t = dds::now_ns();
    // Live means live: what waited out an outage in the queue is stale (and in the store anyway).
    const auto* arm = std::get_if<armtrack_msg_ArmState>(&*item);
    const auto* health = std::get_if<armtrack_msg_NodeHealth>(&*item);
    if ((arm && t - arm->t_meas_ns > kLiveMaxAgeNs) || (health && t - health->t_ns > 5 * kLiveMaxAgeNs)) {
      ++live_stale_;
      continue;
    }
    WriteWatch w(write_started_ns_[0]);
    try {
      if (const auto* a = std::get_if<armtrack_msg_ArmState>(&*item))
        wan_->arm.try_write(*a, t);
      else if (const auto* h = std::get_if<armtrack_msg_NodeHealth>(&*item))
        wan_->health.try_write(*h, t);
      else if (const auto* e = std::get_if<EndOfStream>(&*item))
        wan_->arm.dispose(e->key);
      else
        wan_->info.try_write(std::get<armtrack_msg_SessionInfo>(*item), t);
      ++live_sent_;
    } catch (const std::exception& e) {
      log_(std::string("live sample not sent: ") + e.what());
    }
  }
}

// The forwarder's thread: heartbeats and acknowledgements in, batches out. The forwarder is made once
// the home's store exists (the recorder creates it).
void HomeLink::forward() {
  while (!stop_) {
    try {
      forward_once();
    } catch (const store::StoreError& e) {
      // Read again through a new connection: one opened while the recorder was still creating the
      // file kept reading it as "malformed" although the file was sound (seen with 20 homes starting
      // at once on a loaded machine). A new forwarder resumes from the hospital's marks.
      log_(std::string("store-and-forward: ") + e.what() + " (the store is opened again in 1 s)");
      forwarder_.reset();
      std::this_thread::sleep_for(1s);
    } catch (const std::exception& e) {
      // The store busy or damaged, a DDS call refused: said, then tried again; nothing is lost, the
      // hospital's marks say where to resume.
      log_(std::string("store-and-forward: ") + e.what() + " (retrying in 1 s)");
      std::this_thread::sleep_for(1s);
    }
  }
}

void HomeLink::forward_once() {
  {
    const std::int64_t now_ns = dds::now_ns();
    if (!forwarder_ && now_ns >= next_try_ns_) {
      next_try_ns_ = now_ns + 1'000'000'000;
      std::error_code ec;
      if (std::filesystem::exists(o_.db, ec)) try {
          // Only once the recorder has committed the store's schema: a read-write open of the file it
          // has just made, still empty, would create the schema beside it (armtrack's Database
          // initialises an empty file), and the two connections fell out.
          (void)store::Database(o_.db, store::OpenOptions::watcher()).list_sessions();
          forwarder_ = std::make_unique<Forwarder>(o_.db, o_.patient, o_.forward);
          log_("reading the home's store " + o_.db);
        } catch (const std::exception& e) {
          log_(std::string("cannot read the home's store yet: ") + e.what());
        }
    }
    (void)wan_->ws.wait(20ms);
    const auto now = Forwarder::Clock::now();
    wan_->ack.take_each(
        [&](const armtrack_msg_LinkAck& a, const dds_sample_info_t& info) {
          if (!info.valid_data || o_.patient != a.patient_id) return;
          last_hello_ns_ = dds::now_ns();
          if (forwarder_) forwarder_->on_ack(a, now);
        },
        256);
    if (!forwarder_) return;
    if (!heard(dds::now_ns()) && online_) forwarder_->on_offline();
    for (const auto& out : forwarder_->next(now)) {
      WriteWatch w(write_started_ns_[1]);
      const auto sample = to_sample(o_.patient, out);
      const dds_return_t rc = wan_->batch.try_write(sample, dds::now_ns());
      if (rc < 0)
        log_(std::string("a batch was not written (") + dds_strretcode(rc) + "): it is sent again later");
    }
    std::lock_guard lk(fwd_mutex_);
    fwd_stats_ = forwarder_->stats();
  }
}

std::optional<std::string> HomeLink::poll(std::chrono::milliseconds wait) {
  (void)local_->ws.wait(wait);
  const std::int64_t now = dds::now_ns();
  local_->arm_buf.clear();
  while (local_->arm.take(local_->arm_buf, 256) > 0) {
  }
  // At most --live-rate: a sample goes when the one sent before is a period old, less 10 % for the
  // jitter of measurement times (0.75 sent every third 100 Hz sample, 33 Hz for 25).
  const auto min_gap = o_.live_arm_rate_hz > 0 ? static_cast<std::int64_t>(0.9e9 / o_.live_arm_rate_hz) : -1;
  for (const auto& s : local_->arm_buf) {
    if (!s.info.valid_data || !loop_.fresh(s.data)) continue;
    arm_stats_.rate.tick();
    ++arm_stats_.samples;
    if (min_gap > 0 && s.data.t_meas_ns - last_arm_ns_ >= min_gap) {
      last_arm_ns_ = s.data.t_meas_ns;
      if (live_instance_ && std::string(live_instance_->session_id) != s.data.session_id) end_live_stream();
      live_instance_ = s.data;
      live_instance_seen_ns_ = now;
      live_.push(s.data);
    }
  }
  // The fusion's stream has stopped (a session ended, the node stopped): end its instance on the WAN
  // after half the WAN deadline, before the hospital counts a missed deadline.
  if (live_instance_ && now - live_instance_seen_ns_ > 500'000'000) end_live_stream();
  local_->health_buf.clear();
  local_->health.take(local_->health_buf, 256);
  for (const auto& s : local_->health_buf)
    if (s.info.valid_data && loop_.fresh(s.data)) live_.push(s.data);
  local_->info_buf.clear();
  local_->info.take(local_->info_buf, 16);
  for (const auto& s : local_->info_buf) {
    if (!s.info.valid_data || !loop_.fresh(s.data)) continue;
    live_.push(s.data);
    if (s.data.state == armtrack_msg_SESSION_CLOSED && live_instance_ &&
        std::string(live_instance_->session_id) == s.data.session_id)
      end_live_stream();
  }
  if (now >= next_health_ns_) {
    next_health_ns_ = now + static_cast<std::int64_t>(o_.health_period_s * 1e9);
    publish_health(now);
  }
  if (now >= next_nodelay_ns_) {
    // Cyclone leaves Nagle's algorithm on for its connection to the hospital (tcp_nodelay.hpp); a new
    // connection after an outage is found here within a second.
    next_nodelay_ns_ = now + 1'000'000'000;
    if (set_tcp_nodelay_on_port(static_cast<int>(o_.hospital_port)) > 0 && !said_nodelay_) {
      said_nodelay_ = true;
      log_("TCP_NODELAY set on the connection to the hospital (Cyclone leaves Nagle's algorithm on)");
    }
  }
  return watchdog(now);
}

void HomeLink::end_live_stream() {
  live_.push(EndOfStream{*live_instance_});
  live_instance_.reset();
}

bool HomeLink::heard(std::int64_t now) const {
  const std::int64_t t = last_hello_ns_;
  return t > 0 && now - t < static_cast<std::int64_t>(o_.offline_after_s * 1e9);
}

std::optional<std::string> HomeLink::watchdog(std::int64_t now) {
  const bool on = heard(now);
  if (on != online_.load()) {
    online_ = on;
    since_ns_ = now;
    char b[96];
    std::snprintf(b, sizeof b, "offline: no heartbeat from the hospital for %.1f s", o_.offline_after_s);
    log_(on ? std::string("online: the hospital's heartbeat is coming") : std::string(b));
  }
  was_online_ |= on;
  if (!was_online_ && !said_unanswered_ && now - since_ns_ > 15'000'000'000) {
    said_unanswered_ = true;
    log_(
        "the hospital's port answers but the hospital has not spoken to this home over DDS for 15 s: it "
        "refused this home (certificate, permissions: see the hospital's log) or does not serve its patient");
  }
  const auto limit = static_cast<std::int64_t>(o_.watchdog_s * 1e9);
  for (const auto& w : write_started_ns_) {
    const std::int64_t t = w.load();
    if (t > 0 && now - t > limit)
      return "a write on the WAN has not returned for " + std::to_string((now - t) / 1'000'000'000) + " s";
  }
  if (was_online_ && now - last_hello_ns_ > limit)
    return "no heartbeat from the hospital for " + std::to_string((now - last_hello_ns_) / 1'000'000'000) +
           " s after being connected";
  return std::nullopt;
}

void HomeLink::publish_health(std::int64_t now) {
  const auto lv = local_->arm.liveliness_changed();
  arm_stats_.alive = lv.alive_count > 0;
  arm_stats_.matched = local_->arm.subscription_matched().current_count;
  arm_stats_.deadline_missed = local_->arm.requested_deadline_missed().total_count;
  const auto st = status();
  for (auto& h : home_health(o_.patient, arm_stats_, st, o_.db, now)) local_->own_health.write(h, now);
}

HomeLinkStatus HomeLink::status() const {
  HomeLinkStatus s;
  s.online = online_;
  s.since_ns = since_ns_;
  {
    std::lock_guard lk(fwd_mutex_);
    s.forward = fwd_stats_;
  }
  s.live_sent = live_sent_;
  s.live_dropped = live_.dropped() + live_stale_;
  s.recorder_running = store::RecorderLock::held_by_other(o_.db);
  return s;
}

}  // namespace armtrack::link
