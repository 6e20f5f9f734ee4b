#pragma once
// What the monitor knows about the bus: per topic and writer the samples, rate, sequence gaps and
// latency from measurement time to receipt; per reader the deadline and liveliness statuses; the
// nodes' own NodeHealth reports. Rendering as a table or JSON.
#include <armtrack/dds/types.hpp>
#include <armtrack/live/health.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <tuple>

namespace armtrack::monitor {

/// One writer of one topic (a writer is told apart by its publication handle and instance key).
struct WriterKey {
  std::string topic;
  std::string patient;
  std::string source;  ///< sensor/camera id or node name, for people
  uint64_t publication = 0;
  bool operator<(const WriterKey& o) const {
    return std::tie(topic, patient, source, publication) <
           std::tie(o.topic, o.patient, o.source, o.publication);
  }
};

struct WriterStats {
  live::StreamStats stats;
  uint64_t last_sequence = 0;
  bool have_sequence = false;
  int64_t last_receipt_ns = 0;
  double last_rate_hz = 0.0;
  double last_p50_us = 0.0, last_p99_us = 0.0, last_max_us = 0.0;
};

/// Reader-side QoS statuses of one topic.
struct TopicStatus {
  uint64_t deadline_missed = 0;
  uint32_t alive_writers = 0;
  uint32_t not_alive_writers = 0;
  uint32_t matched = 0;
  uint64_t lost = 0;
  uint64_t rejected = 0;
  double expected_rate_hz = 0.0;
};

struct Alarm {
  bool any = false;
  std::string why;
};

class BusView {
 public:
  /// A sample of a data topic arrived at `now_ns`; `t_meas_ns` 0 = no measurement time.
  void on_sample(const WriterKey& key, double expected_rate_hz, int64_t t_meas_ns, int64_t now_ns,
                 const uint64_t* sequence);
  void on_health(const armtrack_msg_NodeHealth& h) { health_[std::tie(h.node, h.topic, h.patient_id)] = h; }
  void on_session(const armtrack_msg_SessionInfo& s) { sessions_[s.patient_id] = s; }
  TopicStatus& topic(const std::string& name) { return topics_[name]; }
  /// Session clock of a patient (the playback clock on a playback session).
  int64_t session_clock(const std::string& patient, int64_t wall_ns) const;
  /// Closes a report period: rates and latency percentiles of the period become the shown ones.
  void end_period(int64_t now_ns);
  /// Alarms of the last period: rate below 80 % of expected, deadline missed since the last check,
  /// liveliness lost, a node reporting an alarm.
  Alarm alarms();
  std::string table(int64_t now_ns) const;
  std::string json(int64_t now_ns) const;

 private:
  std::string lookalike_lines() const;  // the vision nodes' look-alikes in view, for the table
  std::map<WriterKey, WriterStats> writers_;
  std::map<std::string, TopicStatus> topics_;
  std::map<std::tuple<std::string, std::string, std::string>, armtrack_msg_NodeHealth> health_;
  std::map<std::string, armtrack_msg_SessionInfo> sessions_;
  std::map<std::string, uint64_t> deadline_seen_;
  int64_t period_start_ns_ = 0;
};

}  // namespace armtrack::monitor
