#include "watch.hpp"

#include "clock.hpp"

#include <armtrack/dds/clock.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

namespace armtrack::demo {

Watch::Watch(const dds::Participant& p, const std::string& partition)
    : sub_(p, qos::partition_qos(partition)),
      t_arm_(qos::make_topic<armtrack_msg_ArmState>(p)),
      t_imu_(qos::make_topic<armtrack_msg_ImuSample>(p)),
      t_det_(qos::make_topic<armtrack_msg_Detection>(p)),
      t_health_(qos::make_topic<armtrack_msg_NodeHealth>(p)),
      t_lagged_(qos::make_topic<armtrack_msg_ArmState>(p, qos::Stream::kArmStateLagged)),
      arm_(qos::make_reader(sub_, t_arm_)),
      lagged_(qos::make_reader(sub_, t_lagged_, qos::Stream::kArmStateLagged)),
      imu_(qos::make_reader(sub_, t_imu_)),
      det_(qos::make_reader(sub_, t_det_)),
      health_(qos::make_reader(sub_, t_health_)),
      ws_(p),
      arm_cond_(arm_) {
  ws_.attach(arm_cond_, 1);
}

void Watch::poll(std::chrono::milliseconds timeout) {
  ws_.wait(timeout);
  arm_buf_.clear();
  while (arm_.take(arm_buf_, 256) > 0) {
  }
  const int64_t now = dds::now_ns();
  for (const auto& s : arm_buf_) {
    if (!s.info.valid_data) continue;
    states_.push_back(s.data);
    const double us = static_cast<double>(now - s.data.t_input_source_ns) * 1e-3;
    latency_all_.add(us);
    latency_period_.add(us);
    ++total_.arm_states;
    ++period_.arm_states;
  }
  lagged_buf_.clear();
  while (lagged_.take(lagged_buf_, 256) > 0) {
  }
  for (const auto& s : lagged_buf_)
    if (s.info.valid_data) lagged_states_.push_back(s.data);
  imu_buf_.clear();
  while (imu_.take(imu_buf_, 256) > 0) {
  }
  for (const auto& s : imu_buf_)
    if (s.info.valid_data) {
      imu_in_.push_back(s.data);
      ++total_.imu, ++period_.imu;
    }
  det_buf_.clear();
  while (det_.take(det_buf_, 256) > 0) {
  }
  for (const auto& s : det_buf_)
    if (s.info.valid_data) {
      det_in_.push_back(s.data);
      ++total_.detections, ++period_.detections;
      if (!origin_ns_ && !frame_t_.empty()) origin_ns_ = session_origin_ns(s.data, frame_t_);
    }
  health_buf_.clear();
  while (health_.take(health_buf_, 256) > 0) {
  }
  for (const auto& s : health_buf_) {
    if (!s.info.valid_data || std::strcmp(s.data.node, "fusion") != 0) continue;
    if (std::strcmp(s.data.topic, qos::profile(qos::Stream::kImu).topic) == 0)
      rejected_imu_ = s.data.samples_rejected;
    if (std::strcmp(s.data.topic, qos::profile(qos::Stream::kDetection).topic) == 0)
      rejected_det_ = s.data.samples_rejected;
  }
}

uint64_t Watch::deadline_missed() const {
  return arm_.requested_deadline_missed().total_count + imu_.requested_deadline_missed().total_count +
         det_.requested_deadline_missed().total_count;
}

uint64_t Watch::samples_rejected() const { return rejected_imu_ + rejected_det_; }

std::string Watch::status_line(double elapsed_s) {
  const double dt = elapsed_s > 0 ? elapsed_s : 1.0;
  char line[256];
  const bool have = latency_period_.count() > 0;
  const armtrack_msg_ArmState* last = states_.empty() ? nullptr : &states_.back();
  std::snprintf(
      line, sizeof line,
      "imu %5.1f Hz | det %4.1f Hz | arm %5.1f Hz | latency p50 %6.3f ms p99 %6.3f ms | deadline missed "
      "%llu | elbow %5.1f deg | %s",
      static_cast<double>(period_.imu) / dt, static_cast<double>(period_.detections) / dt,
      static_cast<double>(period_.arm_states) / dt, have ? latency_period_.percentile(0.5) * 1e-3 : NAN,
      have ? latency_period_.percentile(0.99) * 1e-3 : NAN,
      static_cast<unsigned long long>(deadline_missed()), last ? last->elbow_flexion_deg : NAN,
      last ? live::mode_text(*last) : "waiting");
  period_ = {};
  latency_period_.clear();
  return line;
}

}  // namespace armtrack::demo
