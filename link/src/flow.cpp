#include <armtrack/link/flow.hpp>

#include <algorithm>

namespace armtrack::link {

FlowWindow::FlowWindow(FlowOptions o) : o_(o), window_(o.initial_bytes) {}

std::chrono::nanoseconds FlowWindow::base_rtt() const {
  if (minutes_.empty()) return std::chrono::nanoseconds(0);
  auto m = minutes_.front().min;
  for (const auto& x : minutes_) m = std::min(m, x.min);
  return m;
}

void FlowWindow::on_received(std::size_t bytes, std::chrono::nanoseconds rtt, Clock::time_point now) {
  in_flight_ = bytes > in_flight_ ? 0 : in_flight_ - bytes;
  const auto slot = o_.base_history / 10;
  if (minutes_.empty() || now - minutes_.back().start >= slot)
    minutes_.push_back({now, rtt});
  else
    minutes_.back().min = std::min(minutes_.back().min, rtt);
  while (!minutes_.empty() && now - minutes_.front().start > o_.base_history) minutes_.pop_front();
  current_.push_back(rtt);
  while (current_.size() > std::max<std::size_t>(o_.current_filter, 1)) current_.pop_front();
  queueing_ = *std::min_element(current_.begin(), current_.end()) - base_rtt();
  // RFC 6817 section 2.4.2: cwnd += GAIN * off_target * bytes_newly_acked * MSS / cwnd.
  const double target = std::chrono::duration<double>(o_.target).count();
  const double off_target = (target - std::chrono::duration<double>(queueing_).count()) / target;
  const double delta = o_.gain * std::max(off_target, -1.0) * static_cast<double>(bytes) *
                       static_cast<double>(o_.segment_bytes) / static_cast<double>(window_);
  const double next = std::clamp(static_cast<double>(window_) + delta, static_cast<double>(o_.min_bytes),
                                 static_cast<double>(o_.max_bytes));
  window_ = static_cast<std::size_t>(next);
}

void FlowWindow::reset() {
  in_flight_ = 0;
  current_.clear();
  window_ = o_.initial_bytes;
}

}  // namespace armtrack::link
