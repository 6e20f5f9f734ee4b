#include "patient_channel.hpp"

#include <armtrack/dds/clock.hpp>

#include <cstdio>

namespace armtrack::fusion_node {

PatientChannel::PatientChannel(const dds::Participant& p, const Topics& topics, const std::string& patient,
                               const std::string& partition, const live::FusionOptions& options,
                               const dds::WaitSet& ws, dds_attach_t token_base, Receive receive)
    : patient_(patient),
      sub_(p, qos::partition_qos(partition)),
      pub_(p, qos::partition_qos(partition)),
      session_reader_(qos::make_reader(sub_, topics.session)),
      det_reader_(qos::make_reader(sub_, topics.detection)),
      imu_reader_(qos::make_reader(sub_, topics.imu)),
      session_cond_(session_reader_),
      det_cond_(det_reader_),
      imu_cond_(imu_reader_),
      arm_writer_(qos::make_writer(pub_, topics.arm_state)),
      lagged_writer_(qos::make_writer(pub_, topics.arm_state_lagged, qos::Stream::kArmStateLagged)),
      health_writer_(qos::make_writer(pub_, topics.health)),
      fusion_(patient, options) {
  if (receive == Receive::kWaitset) {
    ws.attach(session_cond_, token_base + 0);
    ws.attach(det_cond_, token_base + 1);
    ws.attach(imu_cond_, token_base + 2);
    return;
  }
  // Installed once every member exists; then what arrived before it is taken at once.
  listener_ = std::make_unique<dds::Listener>([this](dds_entity_t reader) {
    // An exception must not unwind through Cyclone's C code: it is kept for the node's thread,
    // which rethrows it from poll_status() (the node then stops with the message, as with a waitset).
    try {
      service(reader);
    } catch (...) {
      const std::lock_guard lock(error_mutex_);
      if (!error_) error_ = std::current_exception();
    }
  });
  session_reader_.set_listener(listener_->get());
  det_reader_.set_listener(listener_->get());
  imu_reader_.set_listener(listener_->get());
  service();
}

PatientChannel::~PatientChannel() { stop_receiving(); }

void PatientChannel::stop_receiving() {
  if (!listener_) return;
  // Not under mutex_: a callback in progress may be waiting for it, and set_listener waits for it.
  imu_reader_.set_listener(nullptr);
  det_reader_.set_listener(nullptr);
  session_reader_.set_listener(nullptr);
  listener_.reset();
}

void PatientChannel::service() {
  const std::lock_guard lock(mutex_);
  take_sessions();
  take_detections();
  take_imu();  // publishes the lagged states, those of a tracker ended by the session or a detection too
}

void PatientChannel::service(dds_entity_t reader) {
  // A listener call is about one reader: only it is taken (the others have their own calls, in
  // the order their samples arrived).
  const std::lock_guard lock(mutex_);
  if (reader == imu_reader_.handle())
    take_imu();
  else if (reader == det_reader_.handle())
    take_detections();
  else
    take_sessions();
  publish_lagged();  // what a tracker ended (session closed, reacquisition) still held
}

void PatientChannel::take_sessions() {
  sessions_.clear();
  while (session_reader_.take(sessions_) > 0) {
  }
  for (const auto& s : sessions_) {
    bool changed = false;
    std::string id = s.data.session_id;  // the key fields are valid in an invalid sample too
    if (s.info.valid_data)
      changed = fusion_.on_session(s.data);
    else if (s.info.instance_state != DDS_IST_ALIVE)
      changed = fusion_.on_session_gone(id);
    if (changed)
      std::fprintf(stderr, "fusion-node: patient %s: session %s %s\n", patient_.c_str(), id.c_str(),
                   fusion_.session_open() ? "open: tracking" : "ended");
  }
}

void PatientChannel::take_detections() {
  dets_.clear();
  while (det_reader_.take(dets_) > 0) {
  }
  const int64_t now = dds::now_ns();
  for (const auto& d : dets_)
    if (d.info.valid_data) fusion_.on_detection(d.data, now);
}

void PatientChannel::take_imu() {
  imus_.clear();
  while (imu_reader_.take(imus_) > 0) {
  }
  for (const auto& s : imus_) {
    if (!s.info.valid_data) continue;
    const auto state = fusion_.on_imu(s.data, s.info.source_timestamp, dds::now_ns());
    if (!state) continue;
    const int64_t t_pub = dds::now_ns();
    arm_writer_.write(*state, t_pub);
    fusion_.on_published(*state, t_pub);
  }
  publish_lagged();
}

void PatientChannel::publish_lagged() {
  for (const auto& state : fusion_.take_lagged()) lagged_writer_.write(state, dds::now_ns());
}

namespace {
template <class T>
live::ReaderStatus status_of(const dds::Reader<T>& r) {
  live::ReaderStatus st;
  st.deadline_missed = r.requested_deadline_missed().total_count;
  st.alive_writers = r.liveliness_changed().alive_count;
  st.matched = r.subscription_matched().current_count;
  st.lost = r.sample_lost().total_count;
  st.rejected = r.sample_rejected().total_count;
  return st;
}
}  // namespace

void PatientChannel::poll_status() {
  {
    const std::lock_guard lock(error_mutex_);
    if (error_) std::rethrow_exception(error_);
  }
  const std::lock_guard lock(mutex_);
  fusion_.set_imu_status(status_of(imu_reader_));
  fusion_.set_detection_status(status_of(det_reader_));
  fusion_.set_arm_state_matched(arm_writer_.publication_matched().current_count);
}

void PatientChannel::publish_health(const std::string& node) {
  const std::lock_guard lock(mutex_);
  for (const auto& h : fusion_.health(node, dds::now_ns())) health_writer_.write(h);
}

}  // namespace armtrack::fusion_node
