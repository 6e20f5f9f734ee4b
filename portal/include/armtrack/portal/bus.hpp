#pragma once
// The portal on the local DDS bus (CYCLONEDDS_URI): every patient's partition (patient.*), readers
// of the causal arm state (armtrack/arm_state), the fixed-lag one (armtrack/arm_state_lagged, #16),
// SessionInfo and NodeHealth, with the QoS profiles of qos/. Samples go to the LiveHub on Cyclone's
// receive thread (a DATA_AVAILABLE listener: no hand-over to another thread before the browser's
// stream is woken). At the hospital the home link's process republishes each home's topics there,
// and its own state as NodeHealth of node "link".
#include <armtrack/portal/live.hpp>

#include <memory>
#include <string>

namespace armtrack::portal {

/// The topic of the fixed-lag track (same type and arm-state profile as armtrack/arm_state).
inline constexpr const char* kLaggedArmStateTopic = "armtrack/arm_state_lagged";

class Bus {
 public:
  /// Joins the domain of CYCLONEDDS_URI and starts feeding `hub`. Throws dds::Error in plain words.
  explicit Bus(LiveHub& hub, const std::string& partition = "patient.*");
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::portal
