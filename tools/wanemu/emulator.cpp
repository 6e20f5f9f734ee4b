#include "emulator.hpp"

#include <sstream>
#include <stdexcept>

namespace armtrack::wanemu {

bool Pipe::admit(std::size_t bytes, Clock::time_point now, bool cut) {
  if (cut) return ++st_.cut, false;
  if (s_.loss > 0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < s_.loss)
    return ++st_.lost, false;
  Clock::time_point t = now;
  if (s_.rate_kbit > 0) {
    // The bytes still to serialise before this frame: what the uplink's queue holds.
    const double backlog_s = link_free_ > now ? std::chrono::duration<double>(link_free_ - now).count() : 0.0;
    const double backlog_bytes = backlog_s * s_.rate_kbit * 1000.0 / 8.0;
    if (backlog_bytes + static_cast<double>(bytes) > static_cast<double>(s_.queue_bytes))
      return ++st_.overflow, false;
    const auto start = link_free_ > now ? link_free_ : now;
    link_free_ = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                             static_cast<double>(bytes) * 8.0 / (s_.rate_kbit * 1000.0)));
    t = link_free_;
  }
  const double jitter =
      s_.jitter_ms > 0 ? std::uniform_real_distribution<double>(-s_.jitter_ms, s_.jitter_ms)(rng_) : 0.0;
  const double delay = std::max(0.0, s_.delay_ms + jitter);
  auto due =
      t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(delay));
  if (due < last_due_) due = last_due_;  // order kept: a frame never overtakes the one before it
  last_due_ = due;
  return true;
}

namespace {
Shape parse_shape(const std::string& text, Shape& back) {
  Shape s;
  std::istringstream in(text);
  std::string kv;
  while (std::getline(in, kv, ',')) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("expected key=value, got '" + kv + "'");
    const std::string k = kv.substr(0, eq);
    const double v = std::stod(kv.substr(eq + 1));
    if (k == "delay")
      s.delay_ms = back.delay_ms = v;
    else if (k == "jitter")
      s.jitter_ms = back.jitter_ms = v;
    else if (k == "loss")
      s.loss = back.loss = v;
    else if (k == "up")
      s.rate_kbit = v;
    else if (k == "down")
      back.rate_kbit = v;
    else if (k == "queue")
      s.queue_bytes = back.queue_bytes = static_cast<std::size_t>(v);
    else
      throw std::invalid_argument("unknown link setting '" + k + "' (delay, jitter, loss, up, down, queue)");
  }
  return s;
}
}  // namespace

LinkSpec parse_link(const std::string& text) {
  std::vector<std::string> f;
  std::istringstream in(text);
  std::string part;
  while (std::getline(in, part, ':')) f.push_back(part);
  if (f.size() < 5 || f.size() > 6)
    throw std::invalid_argument("expected NAME:NS_A:IF_A:NS_B:IF_B[:settings], got '" + text + "'");
  LinkSpec l{f[0], f[1], f[2], f[3], f[4], {}, {}};
  if (f.size() == 6) l.a_to_b = parse_shape(f[5], l.b_to_a);
  return l;
}

}  // namespace armtrack::wanemu
