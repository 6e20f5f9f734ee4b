#pragma once
// A token bucket: what one patient's home may send the hospital per second, with a burst. The
// hospital takes each home's backfill batches and live samples through one (hospital_link.hpp), so
// that a home gone wrong (or a stolen identity) cannot fill the hospital's store or bus faster than a
// patient's sessions do: what is over the limit is dropped unanswered (a batch is sent again by the
// home after its retransmit time, so nothing is lost; live samples are only live), counted, and said.
#include <algorithm>
#include <cstdint>

namespace armtrack::link {

class RateLimit {
 public:
  /// `rate` units per second (0 = no limit), at most `burst` at once.
  RateLimit(double rate, double burst) : rate_(rate), burst_(burst), tokens_(burst) {}
  /// True (and the units taken) when `units` fit at time `now_ns`; false: over the limit.
  bool take(double units, std::int64_t now_ns) {
    if (rate_ <= 0.0) return true;
    if (last_ns_ != 0)
      tokens_ = std::min(burst_, tokens_ + rate_ * static_cast<double>(now_ns - last_ns_) * 1e-9);
    last_ns_ = now_ns;
    if (tokens_ < units) {
      ++refused_;
      return false;
    }
    tokens_ -= units;
    return true;
  }
  std::uint64_t refused() const { return refused_; }

 private:
  double rate_, burst_, tokens_;
  std::int64_t last_ns_ = 0;
  std::uint64_t refused_ = 0;
};

}  // namespace armtrack::link
