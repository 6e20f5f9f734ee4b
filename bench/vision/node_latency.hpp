#pragma once
// The vision node's per-frame latency, end to end: armtrack-vision-node tracks a rendered video at
// its frame rate (each frame's exposure time mapped to now), and this process receives its
// Detections on loopback DDS.
#include "accuracy.hpp"

namespace armtrack::bench {

struct NodeLatency {
  size_t frames = 0;                                              ///< detections received
  double grab_to_publish_p50_ms = 0, grab_to_publish_p99_ms = 0;  ///< the node's own figure (NodeHealth)
  double exposure_to_receipt_p50_ms = 0, exposure_to_receipt_p99_ms = 0, exposure_to_receipt_max_ms = 0;
  double rate_hz = 0;  ///< detections per second received
  std::string error;   ///< why it could not be measured (empty when it was)
};

/// Runs the node (next to this executable) on `video` (written to dir as frames.csv and
/// samples.csv beside it) and measures it.
NodeLatency measure_node_latency(const std::filesystem::path& dir, const RenderedVideo& video);

}  // namespace armtrack::bench
