#pragma once
// The benchmark's look-alike figures beyond the per-scene accuracy (issue 17): how often a detection
// lands on a look-alike (the false-lock rate), how the vision node's start rule does without the
// colour samples (with and without the fusion's gate), and what the look-alike search costs per frame.
#include "accuracy.hpp"

#include <string>
#include <vector>

namespace armtrack::bench {

/// This thread's CPU time, s: the speed on one core, whatever else the machine is running (on a
/// shared machine the wall clock also counts the time other processes had the core).
double thread_cpu_s();
/// Frames per second of CPU time of the tracker started at the samples, over `reps` passes.
double tracker_fps(const std::vector<cv::Mat>& frames, const vision::ColourModel& model,
                   const std::vector<vision::ColourSample>& samples, int reps,
                   const vision::TrackerOptions& options = {});

/// A part's own check: value against a target (at most or at least); false on a miss.
using Check = void (*)(const char* what, double value, double target, bool at_most, const char* unit);

/// Detections on a look-alike over all detections of the look-alike scenes tracked from the colour
/// samples (part 1b's scores): printed, and checked to be 0.
void false_lock_rate(const std::vector<Score>& scores, Check check);

/// The vision node's start with a colour model but no samples and no saved region: the tracker on
/// each look-alike video without a gate (it must refuse to guess between look-alikes, never lock on
/// one) and with the fusion's gate (a wrist prior 2 cm off the truth, 3 cm sigma, every frame),
/// which must find the band and never a look-alike.
void start_without_samples(const std::vector<RenderedVideo>& videos, const std::vector<const char*>& names,
                           Check check);

/// Per-frame cost of the tracker on one core (this thread's CPU time) on a look-alike video: as
/// configured (whole-frame look-alike searches while tracking) and with those searches off.
void lookalike_search_cost(const std::vector<cv::Mat>& frames, const RenderedVideo& video);

}  // namespace armtrack::bench
