#pragma once
// A user-space WAN emulator for the link's tests and benchmark. This kernel has no `tc netem`
// (FACTS.md: sch_netem not built), so each emulated link is a pair of TAP devices, one in each of two
// network namespaces, with this program forwarding Ethernet frames between them: one-way delay with
// jitter, random loss, a rate limit with a bounded queue (a home's uplink), and a cut on demand (an
// outage the hosts cannot see: interfaces stay up, every frame is dropped). Jitter keeps each
// direction in order (a frame never overtakes the one before it), as on a real access link; netem's
// default reorders, which real uplinks do not.
#include <chrono>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

namespace armtrack::wanemu {

/// One direction of a link.
struct Shape {
  double delay_ms = 40.0;               ///< one-way delay
  double jitter_ms = 10.0;              ///< uniform in [-jitter, +jitter], order kept
  double loss = 0.02;                   ///< probability a frame is lost
  double rate_kbit = 0.0;               ///< 0 = unlimited
  std::size_t queue_bytes = 64 * 1024;  ///< with a rate: frames beyond this wait are dropped (tail drop)
};

/// Counters of one direction.
struct DirStats {
  std::uint64_t frames = 0, bytes = 0;            ///< forwarded
  std::uint64_t lost = 0, cut = 0, overflow = 0;  ///< dropped: loss, a cut, a full queue
};

/// Frames of one direction on their way: timing and order (pure; tested without TAP devices).
class Pipe {
 public:
  using Clock = std::chrono::steady_clock;
  Pipe(Shape s, std::uint32_t seed) : s_(s), rng_(seed) {}
  /// A frame of `bytes` arrived at `now`: kept (true) or dropped.
  bool admit(std::size_t bytes, Clock::time_point now, bool cut);
  /// The time the frame admitted last leaves.
  Clock::time_point due_of_last() const { return last_due_; }
  const DirStats& stats() const { return st_; }
  void count_sent(std::size_t bytes) {
    ++st_.frames;
    st_.bytes += bytes;
  }
  /// Bytes admitted and not yet sent (for the queue limit).
  void sent(std::size_t bytes) { queued_ -= std::min(queued_, bytes); }

 private:
  Shape s_;
  std::mt19937 rng_;
  Clock::time_point link_free_{}, last_due_{};
  std::size_t queued_ = 0;
  DirStats st_;
};

/// A link between interface `a_if` in namespace `a_ns` and `b_if` in `b_ns`.
struct LinkSpec {
  std::string name;  ///< for control and counters ("home1")
  std::string a_ns, a_if, b_ns, b_if;
  Shape a_to_b, b_to_a;
};

/// Parses "NAME:NS_A:IF_A:NS_B:IF_B[:delay=40,jitter=10,loss=0.02,up=2000,down=0,queue=65536]";
/// up = the rate from A to B (kbit/s), down = from B to A. Throws std::invalid_argument.
LinkSpec parse_link(const std::string& text);

}  // namespace armtrack::wanemu
