#pragma once
// How much of the backfill may be on its way at once: a delay-based window after LEDBAT (RFC 6817).
// Backfill batches and the live stream share the home's one TCP connection to the hospital, and
// batches queued in front of a live sample delay it. The window grows while the round trip of a
// batch (sent -> its receipt acknowledged) stays within `target` of the smallest one seen, and
// shrinks when it does not, so that backfill takes what the uplink has to spare and the queue in
// front of the live stream stays about `target` long, whatever the uplink's speed. Pure: the caller
// passes the clock.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>

namespace armtrack::link {

struct FlowOptions {
  std::size_t min_bytes = 16 * 1024;        ///< the window never shrinks below this
  std::size_t max_bytes = 2 * 1024 * 1024;  ///< nor grows above this
  std::size_t initial_bytes = 64 * 1024;    ///< at start and after a timeout
  std::chrono::milliseconds target{30};     ///< queueing delay allowed in front of the live stream
  double gain = 1.0;                        ///< LEDBAT's GAIN: window growth per round trip
  std::size_t segment_bytes = 8 * 1024;     ///< LEDBAT's MSS: a typical batch
  std::chrono::seconds base_history{60};    ///< the smallest round trip is that of the last minute
  /// Queueing is the smallest of the last this many round trips over the base (RFC 6817's
  /// CURRENT_FILTER): one batch held up by a TCP retransmission (a lost segment costs a round trip)
  /// is no queue, and must not shrink the window; a queue delays every batch.
  std::size_t current_filter = 4;
};

class FlowWindow {
 public:
  using Clock = std::chrono::steady_clock;
  explicit FlowWindow(FlowOptions o = {});

  /// True when a batch of `bytes` may be sent now (always when nothing is in flight).
  bool can_send(std::size_t bytes) const { return in_flight_ == 0 || in_flight_ + bytes <= window_; }
  void on_sent(std::size_t bytes) { in_flight_ += bytes; }
  /// A batch of `bytes` arrived after `rtt`.
  void on_received(std::size_t bytes, std::chrono::nanoseconds rtt, Clock::time_point now);
  /// Batches in flight were lost (a reconnection, a long silence): nothing is in flight any more,
  /// the window starts over.
  void reset();

  std::size_t window() const { return window_; }
  std::size_t in_flight() const { return in_flight_; }
  /// The smallest round trip of the last base_history; 0 before the first.
  std::chrono::nanoseconds base_rtt() const;
  /// The queueing delay over base_rtt(): that of the fastest of the last `current_filter` round trips.
  std::chrono::nanoseconds queueing() const { return queueing_; }

 private:
  struct Minute {
    Clock::time_point start;
    std::chrono::nanoseconds min;
  };
  FlowOptions o_;
  std::size_t window_;
  std::size_t in_flight_ = 0;
  std::deque<Minute> minutes_;                    // rolling minima, one per tenth of base_history
  std::deque<std::chrono::nanoseconds> current_;  // the last current_filter round trips
  std::chrono::nanoseconds queueing_{0};
};

}  // namespace armtrack::link
