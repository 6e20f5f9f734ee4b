#pragma once
// The DDS side of one patient in the fusion node: readers of ImuSample, Detection and SessionInfo
// and writers of ArmState (causal and lagged) and NodeHealth on the patient's partition, around a
// live::PatientFusion.
#include <armtrack/dds/listener.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/live/fusion.hpp>
#include <armtrack/qos/topics.hpp>

#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace armtrack::fusion_node {

/// The topics, created once per participant and shared by every patient.
struct Topics {
  explicit Topics(const dds::Participant& p)
      : imu(qos::make_topic<armtrack_msg_ImuSample>(p)),
        detection(qos::make_topic<armtrack_msg_Detection>(p)),
        session(qos::make_topic<armtrack_msg_SessionInfo>(p)),
        arm_state(qos::make_topic<armtrack_msg_ArmState>(p)),
        arm_state_lagged(qos::make_topic<armtrack_msg_ArmState>(p, qos::Stream::kArmStateLagged)),
        health(qos::make_topic<armtrack_msg_NodeHealth>(p)) {}
  dds::Topic<armtrack_msg_ImuSample> imu;
  dds::Topic<armtrack_msg_Detection> detection;
  dds::Topic<armtrack_msg_SessionInfo> session;
  dds::Topic<armtrack_msg_ArmState> arm_state;
  dds::Topic<armtrack_msg_ArmState> arm_state_lagged;  ///< the fixed-lag track (issue #16)
  dds::Topic<armtrack_msg_NodeHealth> health;
};

/// How samples reach the fusion: on Cyclone's receive thread (a DATA_AVAILABLE listener, the
/// default: one thread hand-over less per sample) or on the node's thread through its waitset.
enum class Receive { kListener, kWaitset };

class PatientChannel {
 public:
  /// kWaitset: attaches the read conditions to `ws` with tokens base+0 (session), +1 (detection),
  /// +2 (imu). kListener: installs a DATA_AVAILABLE listener on the three readers instead.
  PatientChannel(const dds::Participant& p, const Topics& topics, const std::string& patient,
                 const std::string& partition, const live::FusionOptions& options, const dds::WaitSet& ws,
                 dds_attach_t token_base, Receive receive);
  /// Removes the listeners (waiting for a callback in progress) before anything else goes.
  ~PatientChannel();
  PatientChannel(const PatientChannel&) = delete;
  PatientChannel& operator=(const PatientChannel&) = delete;
  /// Takes and processes what the patient's readers hold: session and detections before IMU
  /// samples, so that the IMU samples of this wake-up see them. Thread-safe.
  void service();
  /// The same for the one reader a listener call is about. Thread-safe.
  void service(dds_entity_t reader);
  /// Polls the readers' QoS statuses (deadline, liveliness) into the fusion. Thread-safe. Rethrows
  /// what a listener callback threw.
  void poll_status();
  void publish_health(const std::string& node);
  /// Stops the listeners: no sample is processed after this returns. Idempotent.
  void stop_receiving();
  /// The fusion, for the end-of-run summary: call stop_receiving() first.
  const live::PatientFusion& fusion() const { return fusion_; }

 private:
  void take_sessions();
  void take_detections();
  void take_imu();
  void publish_lagged();

  std::string patient_;
  std::mutex mutex_;  // the listener callbacks (one per reader, any receive thread) and the node's thread
  dds::Subscriber sub_;
  dds::Publisher pub_;
  dds::Reader<armtrack_msg_SessionInfo> session_reader_;
  dds::Reader<armtrack_msg_Detection> det_reader_;
  dds::Reader<armtrack_msg_ImuSample> imu_reader_;
  dds::ReadCondition session_cond_, det_cond_, imu_cond_;
  dds::Writer<armtrack_msg_ArmState> arm_writer_;
  dds::Writer<armtrack_msg_ArmState> lagged_writer_;
  dds::Writer<armtrack_msg_NodeHealth> health_writer_;
  live::PatientFusion fusion_;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> sessions_;
  std::vector<dds::Sample<armtrack_msg_Detection>> dets_;
  std::vector<dds::Sample<armtrack_msg_ImuSample>> imus_;
  std::unique_ptr<dds::Listener> listener_;  // installed last, removed first (see the destructor)
  std::mutex error_mutex_;
  std::exception_ptr error_;  // the first exception of a listener callback
};

}  // namespace armtrack::fusion_node
