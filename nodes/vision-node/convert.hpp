#pragma once
// The vision node's only conversions: tracker answer -> Detection, stats -> NodeHealth, the fusion's
// ArmState -> the tracker's prior.
#include <armtrack/dds/types.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/vision/tracker.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace armtrack::vision_node {

struct Identity {
  std::string patient;
  std::string session;
  uint32_t camera_id = 0;
};

/// One frame's Detection: t_exposure_ns on CLOCK_REALTIME (ns since the epoch).
armtrack_msg_Detection to_dds(const vision::BandDetection& d, const Identity& id, uint64_t frame_number,
                              int64_t t_exposure_ns, int64_t exposure_duration_ns, bool was_tracking);

/// What the node says about its view in NodeHealth besides the stream's statistics.
struct ViewStatus {
  uint64_t lost_frames = 0;                      ///< frames without the band so far
  bool source_ok = true;                         ///< the camera or file delivers frames
  std::string source;                            ///< its status ("/dev/video0 open", ...)
  std::vector<vision::ColourRegion> lookalikes;  ///< other objects of the band's colour in view
  std::string refusal;                           ///< "not guessing ..." (empty when tracking)
};

/// NodeHealth of the Detection stream: rate, grab-to-publish latency, lost-target count, and the
/// look-alikes in view (lookalike_count, the largest one's box, said first in the status).
armtrack_msg_NodeHealth make_health(const std::string& node, const std::string& topic, const Identity& id,
                                    live::StreamStats& stats, const ViewStatus& view, int64_t now_ns);

/// The fusion's wrist in an ArmState as the tracker's prior, on `base`'s seconds (ARM_AMBIGUOUS:
/// a wider gate that does not start a track).
vision::WristPrior to_prior(const armtrack_msg_ArmState& s, const live::TimeBase& base);

}  // namespace armtrack::vision_node
