#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/listener.hpp>
#include <armtrack/portal/bus.hpp>
#include <armtrack/qos/topics.hpp>

#include <map>
#include <mutex>

namespace armtrack::portal {

namespace {

LiveSample to_live(const armtrack_msg_ArmState& a, LiveTrack track, std::int64_t now) {
  LiveSample s;
  s.patient = a.patient_id;
  s.session = a.session_id;
  s.track = track;
  s.seq = a.sequence_number;
  s.t_meas_ns = a.t_meas_ns;
  s.t_recv_ns = now;
  s.shoulder = {a.p_shoulder_W.x, a.p_shoulder_W.y, a.p_shoulder_W.z};
  s.elbow = {a.p_elbow_W.x, a.p_elbow_W.y, a.p_elbow_W.z};
  s.wrist = {a.p_wrist_W.x, a.p_wrist_W.y, a.p_wrist_W.z};
  s.flexion_deg = a.elbow_flexion_deg;
  s.elevation_deg = a.shoulder_elevation_deg;
  s.plane_deg = a.shoulder_plane_deg;
  s.rotation_deg = a.shoulder_rotation_deg;
  s.flags = a.flags;
  s.lag_s = a.lag_s;
  return s;
}

NodeReport to_report(const armtrack_msg_NodeHealth& h, std::int64_t now) {
  return {h.node,
          h.topic,
          h.reader,
          h.rate_hz,
          h.expected_rate_hz,
          h.samples,
          h.deadline_missed,
          h.samples_lost,
          h.alive,
          h.alarms,
          h.status,
          now};
}

}  // namespace

/// One arm-state reader (causal or lagged) with the handles it has seen, for per-patient statuses.
struct ArmChannel {
  LiveHub& hub;
  LiveTrack track;
  std::mutex m;
  std::map<dds_instance_handle_t, std::string> instance_patient, writer_patient;
  dds::Listener listener;
  dds::Topic<armtrack_msg_ArmState> topic;
  dds::Reader<armtrack_msg_ArmState> reader;
  std::vector<dds::Sample<armtrack_msg_ArmState>> got;

  ArmChannel(LiveHub& h, LiveTrack t, const dds::Participant& p, const dds::Subscriber& sub, const char* name)
      : hub(h), track(t), topic(make(p, name)), reader(sub, topic, qos::reader_qos(qos::Stream::kArmState)) {
    // The listener goes on once the reader exists, then whatever arrived meanwhile is taken.
    reader.set_listener(wire());
    take();
  }
  ~ArmChannel() { reader.set_listener(nullptr); }

  static dds::Topic<armtrack_msg_ArmState> make(const dds::Participant& p, const char* name) {
    const auto q = qos::topic_qos(qos::Stream::kArmState);
    return dds::Topic<armtrack_msg_ArmState>(p, name, &q);
  }
  const dds_listener_t* wire() {
    listener.on_data_available = [this](dds_entity_t) { take(); };
    listener.on_requested_deadline_missed = [this](dds_entity_t,
                                                   const dds_requested_deadline_missed_status_t& s) {
      std::lock_guard lock(m);
      const auto it = instance_patient.find(s.last_instance_handle);
      if (it != instance_patient.end()) hub.on_deadline_missed(it->second, track, s.total_count);
    };
    listener.on_liveliness_changed = [this](dds_entity_t, const dds_liveliness_changed_status_t& s) {
      std::lock_guard lock(m);
      const auto it = writer_patient.find(s.last_publication_handle);
      if (it == writer_patient.end()) return;
      // A writer that stops asserting its liveliness counts as not alive; one that is deleted (its
      // process ended) leaves the alive count without joining the not-alive one.
      if (s.not_alive_count_change > 0 || s.alive_count_change < 0)
        hub.on_liveliness(it->second, track, false);
      if (s.alive_count_change > 0) hub.on_liveliness(it->second, track, true);
    };
    return listener.get();
  }
  void take() {
    std::lock_guard lock(m);
    got.clear();
    while (reader.take(got, 64) > 0) {
    }
    const auto now = dds::now_ns();
    for (const auto& s : got) {
      if (!s.info.valid_data) continue;
      instance_patient[s.info.instance_handle] = s.data.patient_id;
      writer_patient[s.info.publication_handle] = s.data.patient_id;
      hub.on_sample(to_live(s.data, track, now));
    }
  }
};

struct Bus::Impl {
  LiveHub& hub;
  dds::Participant participant;
  dds::Subscriber subscriber;
  std::unique_ptr<ArmChannel> causal, lagged;
  dds::Topic<armtrack_msg_SessionInfo> t_info;
  dds::Topic<armtrack_msg_NodeHealth> t_health;
  dds::Listener l_info, l_health;
  std::mutex m;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> infos;
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> healths;
  std::unique_ptr<dds::Reader<armtrack_msg_SessionInfo>> r_info;
  std::unique_ptr<dds::Reader<armtrack_msg_NodeHealth>> r_health;

  Impl(LiveHub& h, const std::string& partition)
      : hub(h),
        subscriber(participant, qos::partition_qos(partition)),
        t_info(qos::make_topic<armtrack_msg_SessionInfo>(participant)),
        t_health(qos::make_topic<armtrack_msg_NodeHealth>(participant)) {
    l_info.on_data_available = [this](dds_entity_t) { take_info(); };
    l_health.on_data_available = [this](dds_entity_t) { take_health(); };
    r_info = std::make_unique<dds::Reader<armtrack_msg_SessionInfo>>(qos::make_reader(subscriber, t_info));
    r_health = std::make_unique<dds::Reader<armtrack_msg_NodeHealth>>(qos::make_reader(subscriber, t_health));
    r_info->set_listener(l_info.get());
    r_health->set_listener(l_health.get());
    take_info();  // the open session (transient-local) may have arrived before the listener
    take_health();
    causal = std::make_unique<ArmChannel>(hub, LiveTrack::kCausal, participant, subscriber,
                                          qos::profile(qos::Stream::kArmState).topic);
    lagged =
        std::make_unique<ArmChannel>(hub, LiveTrack::kLagged, participant, subscriber, kLaggedArmStateTopic);
  }
  ~Impl() {
    // No callback runs once its listener is removed; then the readers go.
    if (r_info) r_info->set_listener(nullptr);
    if (r_health) r_health->set_listener(nullptr);
    causal.reset();
    lagged.reset();
    r_info.reset();
    r_health.reset();
  }

  void take_info() {
    std::lock_guard lock(m);
    infos.clear();
    while (r_info && r_info->take(infos, 16) > 0) {
    }
    for (const auto& s : infos) {
      if (!s.info.valid_data) continue;
      const auto& d = s.data;
      hub.on_session(d.patient_id, d.session_id, d.state == armtrack_msg_SESSION_OPEN, d.pattern, d.playback,
                     {d.subject.forward_W.x, d.subject.forward_W.y, d.subject.forward_W.z});
    }
  }
  void take_health() {
    std::lock_guard lock(m);
    healths.clear();
    while (r_health && r_health->take(healths, 64) > 0) {
    }
    const auto now = dds::now_ns();
    for (const auto& s : healths)
      if (s.info.valid_data) hub.on_health(s.data.patient_id, to_report(s.data, now));
  }
};

Bus::Bus(LiveHub& hub, const std::string& partition) : impl_(std::make_unique<Impl>(hub, partition)) {}
Bus::~Bus() = default;

}  // namespace armtrack::portal
