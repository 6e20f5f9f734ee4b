#include "fusion_link.hpp"

#include "convert.hpp"

#include <armtrack/live/convert.hpp>

#include <cstdio>
#include <cstring>

namespace armtrack::vision_node {

FusionLink::FusionLink(const dds::Participant& participant, FusionLinkOptions options)
    : options_(std::move(options)),
      subscriber_(participant, qos::partition_qos(options_.partition)),
      arm_topic_(qos::make_topic<armtrack_msg_ArmState>(participant)),
      session_topic_(qos::make_topic<armtrack_msg_SessionInfo>(participant)),
      arm_reader_(qos::make_reader(subscriber_, arm_topic_)),
      session_reader_(qos::make_reader(subscriber_, session_topic_)),
      camera_given_(options_.camera.has_value()),
      subject_given_(options_.subject.has_value()) {
  stats_.expected_rate_hz = qos::profile(qos::Stream::kArmState).nominal_rate_hz;
}

bool FusionLink::poll() {
  bool changed = false;
  sessions_.clear();
  while (session_reader_.take(sessions_) > 0) {
  }
  for (const auto& s : sessions_) {
    if (!s.info.valid_data || s.data.state != armtrack_msg_SESSION_OPEN) continue;
    if (!options_.session.empty() && options_.session != s.data.session_id) continue;
    // The session's calibration and arm model, unless the command line gave them.
    if (!camera_given_) {
      options_.camera = live::to_est(s.data.camera);
      changed = true;
    }
    if (!subject_given_) {
      options_.subject = live::to_est(s.data.subject);
      changed = true;
    }
  }
  arms_.clear();
  while (arm_reader_.take(arms_) > 0) {
  }
  for (const auto& a : arms_) {
    if (!a.info.valid_data || a.data.track != armtrack_msg_TRACK_CAUSAL) continue;
    if (!options_.session.empty() && options_.session != a.data.session_id) continue;
    ++stats_.samples;
    stats_.rate.tick();
    if (!latest_ || a.data.t_meas_ns > latest_->t_meas_ns) latest_ = a.data;
  }
  return changed;
}

std::optional<vision::ImageGate> FusionLink::gate(int64_t t_ns) const {
  if (!latest_ || !options_.camera) return std::nullopt;
  // Seconds relative to the frame: the frame is at 0.
  const vision::WristPrior prior = to_prior(*latest_, live::TimeBase{t_ns});
  return vision::project_gate(*options_.camera, prior, 0.0, options_.gate);
}

std::optional<double> FusionLink::max_speed_px_s() const {
  if (!options_.camera || !options_.subject) return std::nullopt;
  return vision::max_wrist_speed_px_s(*options_.camera, *options_.subject);
}

armtrack_msg_NodeHealth FusionLink::health(const std::string& node, const std::string& patient,
                                           uint64_t gated, int64_t now_ns) {
  stats_.matched = arm_reader_.subscription_matched().current_count;
  stats_.alive = arm_reader_.liveliness_changed().alive_count > 0;
  char status[128];
  if (!options_.camera)
    std::snprintf(status, sizeof status, "no camera calibration yet (SessionInfo or --camera-yaml): no gate");
  else if (!latest_)
    std::snprintf(status, sizeof status, "no arm state from the fusion yet: no gate");
  else
    std::snprintf(status, sizeof status, "the fusion's wrist gates reacquisitions (%llu frames gated)",
                  static_cast<unsigned long long>(gated));
  return live::make_health(node, arm_reader_.topic_name(), patient, true, stats_, now_ns, 0u, status);
}

}  // namespace armtrack::vision_node
