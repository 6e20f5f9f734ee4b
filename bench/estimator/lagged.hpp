#pragma once
// The fixed-lag track's figures (issue #16): causal, lagged and whole-session smoothed accuracy on the
// same sessions, the lagged track's largest step, covariance consistency, and its CPU per sample.
#include <cstdint>
#include <vector>

namespace armtrack::bench {

/// Seeds 1..seeds of circle, rectangle and reach, `duration_s` each, the lagged track at lag_s.
/// Prints a row per session and the summary against the targets; returns targets missed.
int lagged_block(int seeds, double duration_s, double lag_s);

}  // namespace armtrack::bench
