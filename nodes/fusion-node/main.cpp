// armtrack-fusion-node: ImuSample + Detection + SessionInfo of a patient's partition -> ArmState for
// every IMU sample, at once, and NodeHealth once a second. One process serves one patient, a list
// (--patients P1,P2,...) or every patient that opens a session (--all).
#include "patient_channel.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

using namespace armtrack;
using namespace std::chrono_literals;

namespace {

struct NodeOptions {
  std::string patients;              // comma-separated patient codes
  bool all = false;                  // serve every patient that opens a session
  bool playback = false;             // the playback partitions instead of the live ones
  std::string node = "fusion";       // NodeHealth.node
  double health_period = 1.0;        // s
  double duration = 0.0;             // s; 0 = until SIGINT/SIGTERM
  std::string receive = "listener";  // listener | waitset
  live::FusionOptions fusion;
};

std::string partition_of(const NodeOptions& o, const std::string& patient) {
  return o.playback ? qos::playback_partition(patient) : qos::patient_partition(patient);
}

live::ParseStatus parse(int argc, char** argv, NodeOptions& o) {
  live::Options opts(
      "armtrack-fusion-node",
      "ImuSample + Detection + SessionInfo -> ArmState per IMU sample, NodeHealth every second.");
  opts.add("patients", o.patients, "patient codes to serve, comma-separated (e.g. P1,P2)");
  opts.add("all", o.all, "serve every patient that opens a session (patient.* partitions)");
  opts.add("playback", o.playback, "read the playback partitions (playback.CODE) instead of the live ones");
  opts.add("node", o.node, "node name in NodeHealth");
  opts.add("health-period", o.health_period, "seconds between NodeHealth reports");
  opts.add("duration", o.duration, "seconds to run; 0 = until SIGINT/SIGTERM");
  opts.add("receive", o.receive,
           "listener (samples processed on Cyclone's receive thread, lowest latency) or waitset "
           "(on the node's own thread)");
  opts.add("method", o.fusion.method,
           "auto (ekf-lm forearm IMU, deterministic upper-arm IMU), ekf-lm, ekf, inertial, deterministic");
  opts.add("history", o.fusion.history_s, "how late a detection may arrive and still be fused, s");
  opts.add(
      "lag", o.fusion.lag_s,
      "the fixed-lag track's L on armtrack/arm_state_lagged, s (< 0: no lagged track; not deterministic)");
  opts.add("gyro-aided-orientation", o.fusion.gyro_aided_orientation,
           "filter the sensor's orientation with its gyro (false: use it as measured)");
  opts.add("max-age", o.fusion.gate.max_age_s,
           "reject samples older than this, s (measurement time vs session clock)");
  opts.add("max-future", o.fusion.gate.max_future_s,
           "reject samples ahead of the session clock by more than this, s");
  opts.add("vision-timeout", o.fusion.vision_timeout_s,
           "no detection for this long = vision missing (inertial only), s");
  opts.add("imu-timeout", o.fusion.imu_timeout_s, "no IMU sample for this long = IMU missing (alarm), s");
  opts.add("check-sensor-id", o.fusion.check_sensor_id,
           "reject IMU samples whose sensor_id is not SessionInfo's");
  const auto st = opts.parse(argc, argv);
  if (st != live::ParseStatus::kRun) return st;
  if (o.patients.empty() && !o.all) {
    std::fprintf(stderr, "armtrack-fusion-node: give --patients P1[,P2...] or --all\n");
    return live::ParseStatus::kError;
  }
  if (o.receive != "listener" && o.receive != "waitset") {
    std::fprintf(stderr, "armtrack-fusion-node: --receive: expected listener or waitset, got '%s'\n",
                 o.receive.c_str());
    return live::ParseStatus::kError;
  }
  if (!o.fusion.method.empty() && o.fusion.method != "auto" && !live::parse_method(o.fusion.method)) {
    std::fprintf(
        stderr,
        "armtrack-fusion-node: --method: expected auto, ekf-lm, ekf, inertial or deterministic, got '%s'\n",
        o.fusion.method.c_str());
    return live::ParseStatus::kError;
  }
  for (const auto& p : live::split_list(o.patients))
    if (!qos::valid_patient_code(p)) {
      std::fprintf(stderr,
                   "armtrack-fusion-node: --patients: '%s' is not a patient code [A-Za-z0-9_-]{1,64}\n",
                   p.c_str());
      return live::ParseStatus::kError;
    }
  opts.print_effective();
  return st;
}

/// The patients served: fixed from --patients, grown from SessionInfo on every partition with --all.
class Node {
 public:
  explicit Node(const NodeOptions& o)
      : o_(o),
        topics_(participant_),
        ws_(participant_),
        discovery_sub_(participant_,
                       qos::partition_qos(o.playback ? "playback.*" : qos::kAllPatientsPartition)),
        discovery_(qos::make_reader(discovery_sub_, topics_.session)),
        discovery_cond_(discovery_),
        never_(participant_) {
    // With listeners and a fixed patient list nothing else is attached, and Cyclone returns at once
    // from a wait on an empty waitset: the never-set guard keeps the 20 ms wait a wait.
    ws_.attach(never_, kNeverToken);
    for (const auto& p : live::split_list(o.patients)) add(p);
    if (o.all) ws_.attach(discovery_cond_, kDiscoveryToken);
  }

  void run() {
    auto next_status = std::chrono::steady_clock::now();
    auto next_health = next_status + std::chrono::duration<double>(o_.health_period);
    const auto end = next_status + std::chrono::duration<double>(o_.duration);
    while (!live::stop_requested() && (o_.duration <= 0 || std::chrono::steady_clock::now() < end)) {
      for (const auto token : ws_.wait(20ms)) {
        if (token == kDiscoveryToken)
          discover();
        else if (token != kNeverToken)
          channels_[static_cast<size_t>(token / 4)]->service();
      }
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_status) {  // liveliness and deadline statuses, 20 times a second
        for (auto& c : channels_) c->poll_status();
        next_status = now + 50ms;
      }
      if (now >= next_health) {
        for (auto& c : channels_) c->publish_health(o_.node);
        next_health += std::chrono::duration<double>(o_.health_period);
      }
    }
  }

  /// Stops every patient's processing (listeners included) and prints what each did.
  void summary() const {
    for (const auto& c : channels_) c->stop_receiving();
    for (const auto& c : channels_) {
      const auto& f = c->fusion();
      std::fprintf(
          stderr,
          "fusion-node: patient %s: %llu arm states; IMU rejected %llu (%s); detections rejected %llu (%s)\n",
          f.patient_id().c_str(), static_cast<unsigned long long>(f.arm_states()),
          static_cast<unsigned long long>(f.imu_rejects().total()), f.imu_rejects().summary().c_str(),
          static_cast<unsigned long long>(f.detection_rejects().total()),
          f.detection_rejects().summary().c_str());
    }
  }

 private:
  static constexpr dds_attach_t kDiscoveryToken = -1;
  static constexpr dds_attach_t kNeverToken = -2;

  void add(const std::string& patient) {
    if (index_.count(patient)) return;
    index_[patient] = channels_.size();
    channels_.push_back(std::make_unique<fusion_node::PatientChannel>(
        participant_, topics_, patient, partition_of(o_, patient), o_.fusion, ws_,
        static_cast<dds_attach_t>(channels_.size() * 4),
        o_.receive == "waitset" ? fusion_node::Receive::kWaitset : fusion_node::Receive::kListener));
    std::fprintf(stderr, "fusion-node: serving patient %s on partition %s\n", patient.c_str(),
                 partition_of(o_, patient).c_str());
  }

  void discover() {
    found_.clear();
    while (discovery_.take(found_) > 0) {
    }
    for (const auto& s : found_)
      if (s.info.valid_data && s.data.state == armtrack_msg_SESSION_OPEN &&
          qos::valid_patient_code(s.data.patient_id))
        add(s.data.patient_id);
  }

  NodeOptions o_;
  dds::Participant participant_;
  fusion_node::Topics topics_;
  dds::WaitSet ws_;
  dds::Subscriber discovery_sub_;
  dds::Reader<armtrack_msg_SessionInfo> discovery_;
  dds::ReadCondition discovery_cond_;
  dds::GuardCondition never_;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> found_;
  std::vector<std::unique_ptr<fusion_node::PatientChannel>> channels_;
  std::map<std::string, size_t> index_;
};

}  // namespace

int main(int argc, char** argv) {
  NodeOptions o;
  if (const auto st = parse(argc, argv, o); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::install_stop_handler();
  try {
    Node node(o);
    node.run();
    node.summary();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-fusion-node: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "armtrack-fusion-node: stopped\n");
  return 0;
}
