#pragma once
// What the vision node reads from the patient's partition besides its camera (issue 17): the session
// (its camera calibration and arm model, unless given on the command line) and the fusion's causal
// ArmState, whose predicted wrist gates the tracker's reacquisitions.
#include <armtrack/live/health.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace armtrack::vision_node {

struct FusionLinkOptions {
  std::string partition;                   ///< the patient's (qos::patient_partition)
  std::string session;                     ///< only this session's ArmState ("" = any)
  std::optional<est::CameraModel> camera;  ///< --camera-yaml (else SessionInfo's)
  std::optional<est::Subject> subject;     ///< --subject-yaml (else SessionInfo's)
  vision::WristGateOptions gate;
};

class FusionLink {
 public:
  FusionLink(const dds::Participant& participant, FusionLinkOptions options);

  /// Takes what arrived. True when the camera or the subject changed (the band's speed limit).
  bool poll();
  /// The gate of a frame exposed at t_ns (ns since the epoch); nullopt without a camera or without
  /// an ArmState near that time.
  std::optional<vision::ImageGate> gate(int64_t t_ns) const;
  /// How fast the band can move in the image (3 m/s at the wrist's nearest), when camera and
  /// subject are known.
  std::optional<double> max_speed_px_s() const;
  /// The ArmState reader's health: samples, rate, matched writers, and the status text.
  armtrack_msg_NodeHealth health(const std::string& node, const std::string& patient, uint64_t gated,
                                 int64_t now_ns);

 private:
  FusionLinkOptions options_;
  dds::Subscriber subscriber_;
  dds::Topic<armtrack_msg_ArmState> arm_topic_;
  dds::Topic<armtrack_msg_SessionInfo> session_topic_;
  dds::Reader<armtrack_msg_ArmState> arm_reader_;
  dds::Reader<armtrack_msg_SessionInfo> session_reader_;
  std::vector<dds::Sample<armtrack_msg_ArmState>> arms_;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> sessions_;
  std::optional<armtrack_msg_ArmState> latest_;  // the newest causal state of the session
  bool camera_given_, subject_given_;            // on the command line: SessionInfo's are not used
  live::StreamStats stats_;
};

}  // namespace armtrack::vision_node
