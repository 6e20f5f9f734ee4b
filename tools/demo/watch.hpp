#pragma once
// What `armtrack demo` watches on the bus for its status line and its summary: ArmState (collected
// for the accuracy table; latency from the IMU sample's publication to receipt here), the input
// streams' rates, deadline misses, and the fusion node's NodeHealth (rejected samples).
#include <armtrack/dds/waitset.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/qos/topics.hpp>

#include <optional>
#include <string>
#include <vector>

namespace armtrack::demo {

struct Counters {
  uint64_t imu = 0, detections = 0, arm_states = 0;
};

class Watch {
 public:
  Watch(const dds::Participant& p, const std::string& partition);
  /// Takes whatever arrived (call often; waits up to `timeout` for data).
  void poll(std::chrono::milliseconds timeout);
  /// "imu 100 Hz | det 25 Hz | arm 100 Hz | latency p50 0.21 ms p99 0.90 ms | deadline missed 0 |
  /// elbow 45.1 deg | fused" over the time since the previous call.
  std::string status_line(double elapsed_s);
  /// Deadline misses of the three streams since they started (read before the nodes stop).
  uint64_t deadline_missed() const;
  /// Rejected samples the fusion node reported (its last NodeHealth).
  uint64_t samples_rejected() const;
  const std::vector<armtrack_msg_ArmState>& states() const { return states_; }
  /// The fixed-lag track (armtrack/arm_state_lagged), as it arrived.
  const std::vector<armtrack_msg_ArmState>& lagged_states() const { return lagged_states_; }
  const live::LatencyStats& latency_all() const { return latency_all_; }
  bool vision_seen() const { return total_.detections > 0; }
  /// The inputs as they came over the bus (what the fusion node saw), for the offline comparison.
  const std::vector<armtrack_msg_ImuSample>& imu_inputs() const { return imu_in_; }
  const std::vector<armtrack_msg_Detection>& detection_inputs() const { return det_in_; }
  /// With the rendered video's frame times set: the vision node's session origin (clock.hpp), known
  /// from its first detection on.
  void set_frame_times(std::vector<double> frame_t) { frame_t_ = std::move(frame_t); }
  std::optional<int64_t> vision_origin_ns() const { return origin_ns_; }

 private:
  dds::Subscriber sub_;
  dds::Topic<armtrack_msg_ArmState> t_arm_;
  dds::Topic<armtrack_msg_ImuSample> t_imu_;
  dds::Topic<armtrack_msg_Detection> t_det_;
  dds::Topic<armtrack_msg_NodeHealth> t_health_;
  dds::Topic<armtrack_msg_ArmState> t_lagged_;
  dds::Reader<armtrack_msg_ArmState> arm_;
  dds::Reader<armtrack_msg_ArmState> lagged_;
  dds::Reader<armtrack_msg_ImuSample> imu_;
  dds::Reader<armtrack_msg_Detection> det_;
  dds::Reader<armtrack_msg_NodeHealth> health_;
  dds::WaitSet ws_;
  dds::ReadCondition arm_cond_;
  std::vector<armtrack_msg_ArmState> states_, lagged_states_;
  std::vector<armtrack_msg_ImuSample> imu_in_;
  std::vector<armtrack_msg_Detection> det_in_;
  std::vector<double> frame_t_;
  std::optional<int64_t> origin_ns_;
  live::LatencyStats latency_all_{1 << 20};
  live::LatencyStats latency_period_{4096};
  Counters total_, period_;
  uint64_t rejected_imu_ = 0, rejected_det_ = 0;
  std::vector<dds::Sample<armtrack_msg_ArmState>> arm_buf_, lagged_buf_;
  std::vector<dds::Sample<armtrack_msg_ImuSample>> imu_buf_;
  std::vector<dds::Sample<armtrack_msg_Detection>> det_buf_;
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> health_buf_;
};

}  // namespace armtrack::demo
