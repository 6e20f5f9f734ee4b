#include "convert.hpp"

#include <algorithm>
#include <cstdio>

namespace armtrack::vision_node {

namespace {
void copy_code(char* dst, const std::string& src) {
  std::snprintf(dst, 65, "%s", src.c_str());  // Code is string<64>
}
}  // namespace

armtrack_msg_Detection to_dds(const vision::BandDetection& d, const Identity& id, uint64_t frame_number,
                              int64_t t_exposure_ns, int64_t exposure_duration_ns, bool was_tracking) {
  armtrack_msg_Detection m{};
  copy_code(m.patient_id, id.patient);
  copy_code(m.session_id, id.session);
  m.camera_id = id.camera_id;
  m.frame_number = frame_number;
  m.t_exposure_ns = t_exposure_ns;
  m.exposure_duration_ns = exposure_duration_ns;
  // Lost right after tracking = the band went behind something; lost for longer = searching.
  m.state = d.found ? armtrack_msg_DETECTION_OK
                    : (was_tracking ? armtrack_msg_DETECTION_OCCLUDED : armtrack_msg_DETECTION_LOST);
  m.u_px = d.centroid_px.x;
  m.v_px = d.centroid_px.y;
  m.blob_area_px = d.area_px;
  m.ellipse_major_px = std::max(d.ellipse.size.width, d.ellipse.size.height);
  m.ellipse_minor_px = std::min(d.ellipse.size.width, d.ellipse.size.height);
  m.ellipse_angle_deg = d.ellipse.angle;
  m.confidence = d.confidence;
  return m;
}

armtrack_msg_NodeHealth make_health(const std::string& node, const std::string& topic, const Identity& id,
                                    live::StreamStats& stats, const ViewStatus& view, int64_t now_ns) {
  uint32_t alarms = 0;
  if (!view.source_ok) alarms |= live::kAlarmInputMissing;
  const double rate = stats.rate.rate(now_ns);
  if (stats.expected_rate_hz > 0 && rate < 0.8 * stats.expected_rate_hz) alarms |= live::kAlarmRateLow;
  // What the user must act on first: a look-alike in view, a refusal to guess; then the source.
  std::string status = vision::lookalike_status(view.lookalikes);
  if (!view.refusal.empty()) status += (status.empty() ? "" : "; ") + view.refusal;
  status += (status.empty() ? "" : "; ") + view.source + ", " + std::to_string(view.lost_frames) +
            " frames without band";
  stats.alive = view.source_ok;
  auto h = live::make_health(node, topic, id.patient, false, stats, now_ns, alarms, status);
  h.lookalike_count = static_cast<uint32_t>(view.lookalikes.size());
  if (!view.lookalikes.empty()) {
    const cv::Rect& b = view.lookalikes.front().box_px;  // the largest
    h.lookalike_box_px[0] = b.x;
    h.lookalike_box_px[1] = b.y;
    h.lookalike_box_px[2] = b.width;
    h.lookalike_box_px[3] = b.height;
  }
  return h;
}

vision::WristPrior to_prior(const armtrack_msg_ArmState& s, const live::TimeBase& base) {
  return vision::wrist_prior(live::to_est(s, base));  // ARM_AMBIGUOUS -> ambiguous
}

}  // namespace armtrack::vision_node
