#include <armtrack/link/loop_filter.hpp>

namespace armtrack::link {

bool LoopFilter::fresh(const armtrack_msg_ArmState& s) {
  if (s.t_meas_ns <= last_arm_) return false;
  last_arm_ = s.t_meas_ns;
  return true;
}

bool LoopFilter::fresh(const armtrack_msg_NodeHealth& h) {
  if (std::string(h.node) == "link") return false;  // the hospital's own state, never a home's
  auto& t = health_[std::string(h.node) + '\n' + h.topic];
  if (h.t_ns <= t) return false;
  t = h.t_ns;
  return true;
}

bool LoopFilter::fresh(const armtrack_msg_SessionInfo& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(&s);
  std::vector<unsigned char> bytes(p, p + sizeof s);
  auto& last = sessions_[s.session_id];
  if (last == bytes) return false;
  last = std::move(bytes);
  return true;
}

}  // namespace armtrack::link
