// armtrack monitor: a live, top-like view of the armtrack bus. Per topic and writer: rate against
// the profile's expected rate, samples lost (sequence gaps), end-to-end latency from measurement
// time to receipt here; per topic the reader's deadline-missed and liveliness statuses; the nodes'
// NodeHealth reports, with a vision node's other objects of the band's colour in view. --json
// prints one JSON object per period; --fail-on-alarm exits 1 when any alarm was raised during the
// run.
#include "bus_view.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/link_profiles.hpp>
#include <armtrack/qos/topics.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

using namespace armtrack;
using namespace std::chrono_literals;

namespace {

struct MonitorOptions {
  std::string partition = qos::kAllPatientsPartition;  // partition (pattern) to watch
  std::string patient;                                 // shortcut: watch this patient's live partition
  double duration = 0.0;                               // s; 0 = until Ctrl-C
  double interval = 1.0;                               // s between reports
  bool json = false;                                   // JSON lines instead of the table
  bool fail_on_alarm = false;
  bool qos = false;           // print the QoS profiles and exit
  std::string site = "home";  // home | hospital: at the hospital the link relays ArmState at 25 Hz
};

monitor::WriterKey key_of(const armtrack_msg_ImuSample& s, uint64_t pub) {
  return {"imu", s.patient_id, "imu" + std::to_string(s.sensor_id), pub};
}
monitor::WriterKey key_of(const armtrack_msg_Detection& s, uint64_t pub) {
  return {"detection", s.patient_id, "cam" + std::to_string(s.camera_id), pub};
}
// The fixed-lag track has its own row: its latency column is its delay behind the data (L + compute).
monitor::WriterKey key_of(const armtrack_msg_ArmState& s, uint64_t pub) {
  return {s.track == armtrack_msg_TRACK_LAGGED ? "arm_state_lagged" : "arm_state", s.patient_id, "fusion",
          pub};
}
int64_t t_of(const armtrack_msg_ImuSample& s) { return s.t_meas_ns; }
int64_t t_of(const armtrack_msg_Detection& s) { return s.t_exposure_ns; }
int64_t t_of(const armtrack_msg_ArmState& s) { return s.t_meas_ns; }
uint64_t seq_of(const armtrack_msg_ImuSample& s) { return s.sequence_number; }
uint64_t seq_of(const armtrack_msg_Detection& s) { return s.frame_number; }
uint64_t seq_of(const armtrack_msg_ArmState& s) { return s.sequence_number; }

/// One subscribed topic: reader, read condition, and the reader's QoS statuses.
template <class T>
struct Channel {
  qos::Stream stream;
  dds::Topic<T> topic;
  dds::Reader<T> reader;
  dds::ReadCondition cond;
  std::vector<dds::Sample<T>> buf;
  const qos::Profile& profile;
  // At the hospital, streams come as the link relays them (qos/link_profiles.hpp): a reader asking for
  // the home's ArmState deadline would not match them. st: T's own stream, or another of its type
  // (kArmStateLagged: the fixed-lag track, issue #16).
  Channel(const dds::Participant& p, const dds::Subscriber& s, bool relayed,
          qos::Stream st = qos::stream_of<T>())
      : stream(st),
        topic(qos::make_topic<T>(p, st)),
        reader(relayed ? dds::Reader<T>(s, topic, qos::relayed_reader_qos(st))
                       : qos::make_reader(s, topic, st)),
        cond(reader),
        profile(relayed ? qos::relayed_profile(st) : qos::profile(st)) {}

  void poll_status(monitor::TopicStatus& st) {
    st.expected_rate_hz = profile.nominal_rate_hz;
    st.deadline_missed = reader.requested_deadline_missed().total_count;
    const auto lv = reader.liveliness_changed();
    st.alive_writers = lv.alive_count;
    st.not_alive_writers = lv.not_alive_count;
    st.matched = reader.subscription_matched().current_count;
    st.lost = reader.sample_lost().total_count;
    st.rejected = reader.sample_rejected().total_count;
  }
};

template <class T>
void drain(Channel<T>& c, monitor::BusView& view) {
  const double expected = c.profile.nominal_rate_hz;
  c.buf.clear();
  while (c.reader.take(c.buf) > 0) {
  }
  const int64_t now = dds::now_ns();
  for (const auto& s : c.buf) {
    if (!s.info.valid_data) continue;
    if constexpr (std::is_same_v<T, armtrack_msg_NodeHealth>) {
      view.on_health(s.data);
      const std::string topic = s.data.topic;
      const std::string what = std::string(s.data.node) + ":" + topic.substr(topic.rfind('/') + 1);
      view.on_sample({"node_health", s.data.patient_id, what, s.info.publication_handle}, expected, 0, now,
                     nullptr);
    } else if constexpr (std::is_same_v<T, armtrack_msg_SessionInfo>) {
      view.on_session(s.data);
    } else {
      const uint64_t seq = seq_of(s.data);
      view.on_sample(key_of(s.data, s.info.publication_handle), expected, t_of(s.data), now, &seq);
    }
  }
}

void print_profile(const qos::Profile& p) {
  std::printf("%-17s %-24s %6.1f Hz  %s  %s %3d  deadline %6.0f ms  lease %5.0f ms  %s\n  why: %s\n", p.name,
              p.topic, p.nominal_rate_hz, p.reliable ? "reliable   " : "best-effort",
              p.keep_all ? "keep-all" : "depth   ", p.history_depth,
              std::chrono::duration<double, std::milli>(p.deadline).count(),
              std::chrono::duration<double, std::milli>(p.liveliness_lease).count(),
              p.transient_local ? "transient-local" : "volatile", p.why);
}

void print_qos() {
  for (auto stream : qos::kAllStreams) print_profile(qos::profile(stream));
  std::printf("\nThe home-to-hospital link's WAN domain:\n");
  for (auto stream : qos::kAllLinkStreams) print_profile(qos::link_profile(stream));
  std::printf("\nAt the hospital, relayed from the homes (armtrack monitor --site hospital):\n");
  print_profile(qos::relayed_profile(qos::Stream::kArmState));
}

}  // namespace

int main(int argc, char** argv) {
  MonitorOptions o;
  live::Options opts("armtrack monitor",
                     "Live view of the armtrack bus: rates, deadlines, liveliness, latency.");
  opts.add("partition", o.partition, "partition or pattern to watch");
  opts.add("patient", o.patient, "watch only this patient's live partition (overrides --partition)");
  opts.add("duration", o.duration, "seconds to run; 0 = until Ctrl-C");
  opts.add("interval", o.interval, "seconds between reports");
  opts.add("json", o.json, "print one JSON object per report instead of the table");
  opts.add("fail-on-alarm", o.fail_on_alarm, "exit 1 when any alarm was raised during the run");
  opts.add("qos", o.qos, "print the QoS profiles of every stream and exit");
  opts.add("site", o.site,
           "home, or hospital: the streams as the link relays them there (ArmState at 25 Hz)");
  if (auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  if (o.qos) {
    print_qos();
    return 0;
  }
  if (o.site != "home" && o.site != "hospital") {
    std::fprintf(stderr, "armtrack monitor: --site: expected home or hospital, got '%s'\n", o.site.c_str());
    return 2;
  }
  const bool relayed = o.site == "hospital";
  if (!o.patient.empty()) o.partition = qos::patient_partition(o.patient);
  if (!o.json) opts.print_effective();
  live::install_stop_handler();

  dds::Participant p;
  dds::Subscriber sub(p, qos::partition_qos(o.partition));
  Channel<armtrack_msg_ImuSample> imu(p, sub, relayed);
  Channel<armtrack_msg_Detection> det(p, sub, relayed);
  Channel<armtrack_msg_ArmState> arm(p, sub, relayed);
  Channel<armtrack_msg_ArmState> lagged(p, sub, relayed, qos::Stream::kArmStateLagged);
  Channel<armtrack_msg_SessionInfo> ses(p, sub, relayed);
  Channel<armtrack_msg_NodeHealth> health(p, sub, relayed);
  dds::WaitSet ws(p);
  ws.attach(imu.cond, 1);
  ws.attach(det.cond, 2);
  ws.attach(arm.cond, 3);
  ws.attach(ses.cond, 4);
  ws.attach(health.cond, 5);
  ws.attach(lagged.cond, 6);

  monitor::BusView view;
  view.end_period(dds::now_ns());
  const bool tty = isatty(STDOUT_FILENO) && !o.json;
  const auto start = std::chrono::steady_clock::now();
  auto next_report = start + std::chrono::duration<double>(o.interval);
  bool alarm_seen = false;
  while (!live::stop_requested()) {
    ws.wait(20ms);
    drain(ses, view);
    drain(imu, view);
    drain(det, view);
    drain(arm, view);
    drain(lagged, view);
    drain(health, view);
    const auto now = std::chrono::steady_clock::now();
    const bool finished = o.duration > 0 && now - start >= std::chrono::duration<double>(o.duration);
    if (now < next_report && !finished) continue;
    next_report += std::chrono::duration<double>(o.interval);
    imu.poll_status(view.topic("armtrack/imu"));
    det.poll_status(view.topic("armtrack/detection"));
    arm.poll_status(view.topic("armtrack/arm_state"));
    lagged.poll_status(view.topic(qos::profile(qos::Stream::kArmStateLagged).topic));
    health.poll_status(view.topic("armtrack/node_health"));
    const int64_t t = dds::now_ns();
    view.end_period(t);
    const auto alarm = view.alarms();
    alarm_seen = alarm_seen || alarm.any;
    if (o.json) {
      std::printf("%s\n", view.json(t).c_str());
    } else {
      if (tty) std::printf("\033[H\033[2J");
      std::printf("armtrack monitor - partition %s\n\n%s\n%s\n", o.partition.c_str(), view.table(t).c_str(),
                  alarm.any ? ("ALARM: " + alarm.why).c_str() : "no alarm");
    }
    std::fflush(stdout);
    if (finished) break;
  }
  return o.fail_on_alarm && alarm_seen ? 1 : 0;
}
