#include <algorithm>
#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/link/hospital_link.hpp>
#include <armtrack/link/tcp_nodelay.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/qos/link_profiles.hpp>
#include <armtrack/qos/topics.hpp>

#include <random>
#include <stdexcept>

namespace armtrack::link {

using namespace std::chrono_literals;

namespace {

template <class T>
dds::Topic<T> wan_topic(const dds::Participant& p, qos::LinkStream s) {
  const auto q = qos::link_topic_qos(s);
  return dds::Topic<T>(p, qos::link_profile(s).topic, &q);
}

std::uint64_t random_epoch() {
  std::random_device rd;
  return (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(dds::now_ns());
}

}  // namespace

struct HospitalLink::Wan {
  // The hospital's bus first: DDS_DOMAIN_DEFAULT means "an existing domain" to Cyclone once one exists.
  dds::Participant local;
  dds::Domain domain;
  dds::Participant p;
  dds::Topic<armtrack_msg_LinkBatch> t_batch;
  dds::Topic<armtrack_msg_LinkAck> t_ack;
  dds::Topic<armtrack_msg_ArmState> t_arm;
  dds::Topic<armtrack_msg_NodeHealth> t_health;
  dds::Topic<armtrack_msg_SessionInfo> t_info;
  dds::WaitSet ws;
  dds::Topic<armtrack_msg_ArmState> l_arm;
  dds::Topic<armtrack_msg_NodeHealth> l_health;
  dds::Topic<armtrack_msg_SessionInfo> l_info;

  explicit Wan(const HospitalLinkOptions& o)
      : local(),
        domain(static_cast<dds_domainid_t>(o.wan.domain),
               hospital_domain_xml(o.wan, static_cast<int>(o.dds_port))),
        p(static_cast<dds_domainid_t>(o.wan.domain)),
        t_batch(wan_topic<armtrack_msg_LinkBatch>(p, qos::LinkStream::kBatch)),
        t_ack(wan_topic<armtrack_msg_LinkAck>(p, qos::LinkStream::kAck)),
        t_arm(wan_topic<armtrack_msg_ArmState>(p, qos::LinkStream::kArmState)),
        t_health(wan_topic<armtrack_msg_NodeHealth>(p, qos::LinkStream::kHealth)),
        t_info(wan_topic<armtrack_msg_SessionInfo>(p, qos::LinkStream::kSession)),
        ws(p),
        l_arm(qos::make_topic<armtrack_msg_ArmState>(local)),
        l_health(qos::make_topic<armtrack_msg_NodeHealth>(local)),
        l_info(qos::make_topic<armtrack_msg_SessionInfo>(local)) {}
};

/// One patient: its partition on the WAN and on the hospital's bus.
struct HospitalLink::Channel {
  std::string patient, subject;
  dds::Publisher pub;
  dds::Subscriber sub;
  dds::Writer<armtrack_msg_LinkAck> ack;
  dds::Reader<armtrack_msg_LinkBatch> batch;
  dds::Reader<armtrack_msg_ArmState> arm;
  dds::Reader<armtrack_msg_NodeHealth> health;
  dds::Reader<armtrack_msg_SessionInfo> info;
  dds::ReadCondition c_batch, c_arm, c_health, c_info;
  dds::Publisher lpub;
  dds::Writer<armtrack_msg_ArmState> l_arm;
  dds::Writer<armtrack_msg_NodeHealth> l_health;
  dds::Writer<armtrack_msg_SessionInfo> l_info;
  LinkMonitor monitor;
  DelayHistogram delay;
  std::uint64_t live_arm = 0, live_health = 0, refusals = 0;
  RateLimit batch_bytes, live_samples;  // what this home may send per second
  std::int64_t over_limit_said_ns = 0;
  LoopFilter loop;  // what this hospital relayed itself, coming back (a home on the same bus)
  std::vector<dds::Sample<armtrack_msg_ArmState>> arm_buf;
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> health_buf;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> info_buf;

  Channel(const EnrolledHome& home, Wan& w, const HospitalLinkOptions& o)
      : patient(home.patient),
        subject(home.subject),
        pub(w.p, qos::partition_qos(home.wan_partition)),
        sub(w.p, qos::partition_qos(home.wan_partition)),
        ack(pub, w.t_ack, qos::link_writer_qos(qos::LinkStream::kAck)),
        batch(sub, w.t_batch, qos::link_reader_qos(qos::LinkStream::kBatch)),
        arm(sub, w.t_arm, qos::link_reader_qos(qos::LinkStream::kArmState)),
        health(sub, w.t_health, qos::link_reader_qos(qos::LinkStream::kHealth)),
        info(sub, w.t_info, qos::link_reader_qos(qos::LinkStream::kSession)),
        c_batch(batch),
        c_arm(arm),
        c_health(health),
        c_info(info),
        lpub(w.local, qos::partition_qos(qos::patient_partition(home.patient))),
        l_arm(lpub, w.l_arm, qos::relayed_writer_qos(qos::Stream::kArmState)),
        l_health(qos::make_writer(lpub, w.l_health)),
        l_info(qos::make_writer(lpub, w.l_info)),
        monitor(home.patient, o.monitor),
        batch_bytes(o.max_kbit_per_patient * 125.0, o.max_kbit_per_patient * 250.0),  // 2 s of burst
        live_samples(o.max_live_per_patient, o.max_live_per_patient * 2.0) {}
};

HospitalLink::HospitalLink(HospitalLinkOptions o, Log log)
    : o_(std::move(o)), log_(std::move(log)), epoch_(random_epoch()) {
  inbox_ = std::make_unique<Inbox>(o_.db, epoch_);
  wan_ = std::make_unique<Wan>(o_);
  dds_attach_t token = 0;
  for (const auto& home : o_.patients) {
    channels_.push_back(std::make_unique<Channel>(home, *wan_, o_));
    Channel& c = *channels_.back();
    for (const dds::ReadCondition* cond : {&c.c_batch, &c.c_arm, &c.c_health, &c.c_info})
      wan_->ws.attach(*cond, ++token);
  }
  if (!o_.delay_log.empty()) {
    delay_log_ = std::fopen(o_.delay_log.c_str(), "a");
    if (delay_log_ == nullptr) throw std::runtime_error("cannot write the delay log " + o_.delay_log);
    std::fprintf(delay_log_, "t_recv_ns,patient,t_meas_ns,delay_ms\n");
  }
  committer_ = std::thread([this] { commit_loop(); });
}

HospitalLink::~HospitalLink() {
  stop_ = true;
  if (committer_.joinable()) committer_.join();
  if (delay_log_) std::fclose(delay_log_);
}

void HospitalLink::commit_loop() {
  const auto period = std::chrono::duration<double>(o_.commit_interval_s);
  while (!stop_) {
    std::this_thread::sleep_for(period);
    std::vector<armtrack_msg_LinkAck> acks;
    try {
      acks = inbox_->commit();
    } catch (const std::exception& e) {
      log_(std::string("the store refused a commit (nothing acknowledged, the homes send it again): ") +
           e.what());
      continue;
    }
    for (const auto& note : inbox_->take_notes()) log_(note);
    const auto copies = inbox_->patients();
    std::lock_guard lk(mutex_);
    for (auto& c : channels_) {
      if (auto it = copies.find(c->patient); it != copies.end()) c->monitor.set_copy(it->second);
      for (const auto& a : acks)
        if (c->patient == a.patient_id) c->ack.try_write(a, a.t_ns);
    }
  }
}

void HospitalLink::take(Channel& c, std::int64_t now) {
  auto refuse = [&](const char* what, const char* named) {
    if (c.refusals++ % 100 == 0)
      log_(std::string("refused a ") + what + " from the home of patient " + c.patient +
           (c.subject.empty() ? "" : " (" + c.subject + ")") + " that names patient " + named +
           ": a home may only send its own patient's data (" + std::to_string(c.refusals) + " so far)");
  };
  // Over the patient's rate limit: dropped unanswered (a batch comes again after its retransmit time),
  // said once a minute.
  auto over_limit = [&](RateLimit& r, double units) {
    if (r.take(units, now)) return false;
    if (now - c.over_limit_said_ns > 60'000'000'000) {
      c.over_limit_said_ns = now;
      log_("the home of patient " + c.patient + (c.subject.empty() ? "" : " (" + c.subject + ")") +
           " sends faster than its limit (" + std::to_string(static_cast<long>(o_.max_kbit_per_patient)) +
           " kbit/s of backfill, " + std::to_string(static_cast<long>(o_.max_live_per_patient)) +
           " live samples/s): " + std::to_string(c.batch_bytes.refused()) + " batches (sent again) and " +
           std::to_string(c.live_samples.refused()) + " live samples dropped so far");
    }
    return true;
  };
  c.batch.take_each(
      [&](const armtrack_msg_LinkBatch& b, const dds_sample_info_t& info) {
        if (!info.valid_data) return;
        if (c.patient != b.patient_id) return refuse("LinkBatch", b.patient_id);
        if (over_limit(c.batch_bytes, static_cast<double>(b.payload._length))) return;
        c.monitor.on_heard(now);
        const auto receipt = inbox_->receive(c.patient, b);
        c.ack.try_write(receipt, receipt.t_ns);
      },
      64);
  c.arm_buf.clear();
  while (c.arm.take(c.arm_buf, 128) > 0) {
  }
  for (const auto& s : c.arm_buf) {
    if (!s.info.valid_data && s.info.instance_state != DDS_IST_ALIVE && c.patient == s.data.patient_id) {
      if (s.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) c.l_arm.dispose(s.data);  // the home ended it
      continue;
    }
    if (!s.info.valid_data || !c.loop.fresh(s.data)) continue;
    if (c.patient != s.data.patient_id) {
      refuse("ArmState", s.data.patient_id);
      continue;
    }
    if (over_limit(c.live_samples, 1.0)) continue;
    ++c.live_arm;
    c.monitor.on_live_arm(s.data.t_meas_ns, now);
    c.delay.add(now - s.data.t_meas_ns);
    if (delay_log_)
      std::fprintf(delay_log_, "%lld,%s,%lld,%.3f\n", static_cast<long long>(now), c.patient.c_str(),
                   static_cast<long long>(s.data.t_meas_ns),
                   static_cast<double>(now - s.data.t_meas_ns) * 1e-6);
    c.l_arm.try_write(s.data, s.info.source_timestamp);
  }
  c.health_buf.clear();
  c.health.take(c.health_buf, 256);
  for (const auto& s : c.health_buf) {
    if (!s.info.valid_data || !c.loop.fresh(s.data)) continue;
    if (c.patient != s.data.patient_id) {
      refuse("NodeHealth", s.data.patient_id);
      continue;
    }
    if (over_limit(c.live_samples, 1.0)) continue;
    ++c.live_health;
    c.monitor.on_home_health(s.data.node, now);
    c.l_health.try_write(s.data, s.info.source_timestamp);
  }
  c.info_buf.clear();
  c.info.take(c.info_buf, 16);
  for (const auto& s : c.info_buf) {
    if (!s.info.valid_data || !c.loop.fresh(s.data)) continue;
    if (c.patient != s.data.patient_id) {
      refuse("SessionInfo", s.data.patient_id);
      continue;
    }
    c.monitor.on_heard(now);
    c.l_info.try_write(s.data, s.info.source_timestamp);
  }
  c.monitor.set_refusals(c.refusals);
}

void HospitalLink::heartbeat(std::int64_t now) {
  if (now >= next_hello_) {
    next_hello_ = now + static_cast<std::int64_t>(o_.hello_period_s * 1e9);
    // What Cyclone sends the homes (receipts, heartbeats, its acknowledgements) without Nagle's wait
    // (tcp_nodelay.hpp): its sockets on its own port, new ones after a home reconnects.
    set_tcp_nodelay_on_port(static_cast<int>(o_.dds_port));
    for (auto& c : channels_) {
      armtrack_msg_LinkAck hello{};
      live::set_text(hello.patient_id, c->patient);
      hello.state = armtrack_msg_LINK_ACK_HELLO;
      hello.epoch = epoch_;
      // The patient's backfill limit (payload bytes a second), so that the home paces to it
      // rather than losing batches to it (IDL: LinkAck.rows of a HELLO).
      hello.rows = static_cast<std::uint64_t>(std::max(o_.max_kbit_per_patient, 0.0) * 125.0);
      hello.t_ns = now;
      c->ack.try_write(hello, now);
    }
  }
  if (now >= next_health_) {
    next_health_ = now + static_cast<std::int64_t>(o_.health_period_s * 1e9);
    for (auto& c : channels_) {
      c->monitor.set_deadline_missed(c->arm.requested_deadline_missed().total_count);
      const auto h = c->monitor.health(now);
      c->l_health.try_write(h, now);
    }
  }
}

void HospitalLink::poll(std::chrono::milliseconds wait) {
  (void)wan_->ws.wait(wait);
  const std::int64_t now = dds::now_ns();
  std::lock_guard lk(mutex_);
  for (auto& c : channels_) take(*c, now);
  heartbeat(now);
}

std::vector<PatientSnapshot> HospitalLink::snapshot() const {
  std::lock_guard lk(mutex_);
  std::vector<PatientSnapshot> out;
  const std::int64_t now = dds::now_ns();
  for (const auto& c : channels_) {
    PatientSnapshot s;
    s.patient = c->patient;
    s.state = c->monitor.state(now);
    s.status = c->monitor.status(now);
    s.live_arm = c->live_arm;
    s.live_health = c->live_health;
    s.deadline_missed = c->arm.requested_deadline_missed().total_count;
    s.refusals = c->refusals;
    s.over_limit = c->batch_bytes.refused() + c->live_samples.refused();
    s.delay_p50_ms = c->delay.percentile(0.5) * 1e-6;
    s.delay_p99_ms = c->delay.percentile(0.99) * 1e-6;
    s.delay_max_ms = static_cast<double>(c->delay.max()) * 1e-6;
    s.delay_samples = c->delay.count();
    s.last_heard_ns = c->monitor.last_heard_ns();
    out.push_back(std::move(s));
  }
  const auto copies = inbox_->patients();
  for (auto& s : out)
    if (auto it = copies.find(s.patient); it != copies.end()) s.copy = it->second;
  return out;
}

}  // namespace armtrack::link
