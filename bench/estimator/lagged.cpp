#include "lagged.hpp"

#include <armtrack/estimator/batch.hpp>
#include <armtrack/estimator/tracker.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/io/simulator.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "metrics.hpp"

namespace armtrack::bench {
namespace {

/// Consistency and continuity of a track against truth, after t_from.
struct Honesty {
  double inside95 = 0.0;     ///< fraction of wrist errors inside the reported 95 % ellipsoid (d^2 <= 7.81)
  long confident_wrong = 0;  ///< states neither ambiguous nor inertial whose wrist error is over 15 cm
  double max_step_m = 0.0;   ///< largest wrist step between consecutive states
};

Honesty honesty(const std::vector<est::ArmEstimate>& states, const std::vector<est::TruthSample>& truth,
                double t_from) {
  Honesty h;
  long n = 0, inside = 0;
  std::size_t j = 0;
  const est::ArmEstimate* prev = nullptr;
  for (const auto& s : states) {
    if (s.t < t_from) continue;
    while (j + 1 < truth.size() && truth[j + 1].t <= s.t + 1e-9) ++j;
    if (std::abs(truth[j].t - s.t) > 1e-6) continue;
    const Eigen::Vector3d e = s.p_wrist_W - truth[j].p_wrist_W;
    const Eigen::Matrix3d C = s.cov_wrist_W + 1e-12 * Eigen::Matrix3d::Identity();
    inside += e.dot(C.ldlt().solve(e)) <= 7.81 ? 1 : 0;
    if (!s.ambiguous && s.mode == est::Mode::kFused && e.norm() > 0.15) ++h.confident_wrong;
    if (prev) h.max_step_m = std::max(h.max_step_m, (s.p_wrist_W - prev->p_wrist_W).norm());
    prev = &s;
    ++n;
  }
  h.inside95 = n > 0 ? static_cast<double>(inside) / static_cast<double>(n) : 0.0;
  return h;
}

struct Session {
  Accuracy causal, lagged, smoothed;
  Honesty h_causal, h_lagged, h_smoothed;
  std::vector<double> lag_cost_us;  ///< per IMU sample: the tracker with the lagged track minus without
};

// The tracker fed sample by sample as the fusion node does; per-sample CPU time of the whole step.
std::vector<double> step_times_us(const io::SessionFolder& s, bool lagged, double lag_s,
                                  std::vector<est::ArmEstimate>* out) {
  est::TrackerOptions options;
  options.lagged = lagged;
  options.fixed_lag.lag_s = lag_s;
  est::Tracker tracker(s.camera, s.subject, options);
  std::vector<double> us;
  us.reserve(s.imu.size());
  std::size_t d = 0;
  for (std::size_t i = 0; i < s.imu.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    tracker.feed_imu(s.imu[i]);
    const double t_next = i + 1 < s.imu.size() ? s.imu[i + 1].t : 1e300;
    while (d < s.detections.size() && s.detections[d].t < t_next) tracker.feed_detection(s.detections[d++]);
    auto got = tracker.take_lagged();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (out) out->insert(out->end(), got.begin(), got.end());
  }
  tracker.finish_lagged();
  if (out) {
    auto got = tracker.take_lagged();
    out->insert(out->end(), got.begin(), got.end());
  }
  return us;
}

Session run_session(const io::SessionFolder& s, double lag_s) {
  Session r;
  est::TrackerOptions options;
  const auto causal = est::fuse_session(s.imu, s.detections, s.camera, s.subject, options, false);
  const auto smoothed = est::fuse_session(s.imu, s.detections, s.camera, s.subject, options, true);
  std::vector<est::ArmEstimate> lagged;
  const auto with = step_times_us(s, true, lag_s, &lagged);
  const auto without = step_times_us(s, false, lag_s, nullptr);
  for (std::size_t i = 0; i < with.size(); ++i) r.lag_cost_us.push_back(std::max(0.0, with[i] - without[i]));
  r.causal = compare(causal.estimates, s.truth, s.imu, 1.0);
  r.lagged = compare(lagged, s.truth, s.imu, 1.0);
  r.smoothed = compare(smoothed.estimates, s.truth, s.imu, 1.0);
  r.h_causal = honesty(causal.estimates, s.truth, 1.0);
  r.h_lagged = honesty(lagged, s.truth, 1.0);
  r.h_smoothed = honesty(smoothed.estimates, s.truth, 1.0);
  return r;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

int lagged_block(int seeds, double duration_s, double lag_s) {
  std::printf(
      "lagged track (L %.2f s): %d seeds x circle/rectangle/reach, %.0f s each; wrist/elbow RMSE and "
      "p99 in cm after the first second\n",
      lag_s, seeds, duration_s);
  std::printf("  %-12s %13s %13s %13s %13s %6s  %-17s %s\n", "session", "causal w/e", "lagged w/e",
              "lag p99 w/e", "smooth w/e", "step", "in95 c/l/s", "confident-wrong c/l/s");
  int missed = 0;
  double sum_lag = 0.0, sum_smooth = 0.0, worst_p99 = 0.0, worst_step = 0.0;
  long worst_p99_missed = 0;
  std::vector<double> cost, in95[3];
  long conf_wrong[3] = {0, 0, 0};
  for (const auto pattern : {io::SimPattern::kCircle, io::SimPattern::kRectangle, io::SimPattern::kReach})
    for (int seed = 1; seed <= seeds; ++seed) {
      io::SimOptions o;
      o.pattern = pattern;
      o.seed = static_cast<std::uint64_t>(seed);
      o.duration_s = duration_s;
      const Session r = run_session(io::simulate(o).session, lag_s);
      const std::string name = std::string(io::sim_pattern_name(pattern)) + " " + std::to_string(seed);
      std::printf(
          "  %-12s %6.2f/%-6.2f %6.2f/%-6.2f %6.2f/%-6.2f %6.2f/%-6.2f %6.2f  %.2f/%.2f/%.2f   %ld/%ld/%ld\n",
          name.c_str(), r.causal.wrist.rmse_m * 100, r.causal.elbow.rmse_m * 100, r.lagged.wrist.rmse_m * 100,
          r.lagged.elbow.rmse_m * 100, r.lagged.wrist.p99_m * 100, r.lagged.elbow.p99_m * 100,
          r.smoothed.wrist.rmse_m * 100, r.smoothed.elbow.rmse_m * 100, r.h_lagged.max_step_m * 100,
          r.h_causal.inside95, r.h_lagged.inside95, r.h_smoothed.inside95, r.h_causal.confident_wrong,
          r.h_lagged.confident_wrong, r.h_smoothed.confident_wrong);
      sum_lag += (r.lagged.wrist.rmse_m + r.lagged.elbow.rmse_m) / 2.0;
      sum_smooth += (r.smoothed.wrist.rmse_m + r.smoothed.elbow.rmse_m) / 2.0;
      const double p99 = std::max(r.lagged.wrist.p99_m, r.lagged.elbow.p99_m);
      worst_p99 = std::max(worst_p99, p99);
      worst_p99_missed += p99 > 0.05 ? 1 : 0;
      worst_step = std::max(worst_step, r.h_lagged.max_step_m);
      cost.insert(cost.end(), r.lag_cost_us.begin(), r.lag_cost_us.end());
      const Honesty* hs[3] = {&r.h_causal, &r.h_lagged, &r.h_smoothed};
      for (int k = 0; k < 3; ++k) {
        in95[k].push_back(hs[k]->inside95);
        conf_wrong[k] += hs[k]->confident_wrong;
      }
    }
  const double n = 3.0 * seeds;
  const double mean_lag = sum_lag / n, mean_smooth = sum_smooth / n;
  const bool acc_ok = mean_lag <= 1.3 * mean_smooth && mean_lag <= 0.02;
  std::printf(
      "  mean (wrist+elbow)/2 RMSE: lagged %.2f cm, smoothed %.2f cm (%.2fx; target <= 1.3x and <= 2.0 "
      "cm)%s\n",
      mean_lag * 100, mean_smooth * 100, mean_lag / mean_smooth, acc_ok ? "" : "  MISSED");
  std::printf(
      "  lagged p99 worst %.2f cm, %ld session(s) over 5 cm (target 0)%s; largest step %.2f cm (target <= "
      "3)%s\n",
      worst_p99 * 100, worst_p99_missed, worst_p99_missed ? "  MISSED" : "", worst_step * 100,
      worst_step <= 0.03 ? "" : "  MISSED");
  missed += (acc_ok ? 0 : 1) + (worst_p99_missed ? 1 : 0) + (worst_step <= 0.03 ? 0 : 1);
  const char* names[3] = {"causal", "lagged", "smoothed"};
  for (int k = 0; k < 3; ++k) {
    const double lo = *std::min_element(in95[k].begin(), in95[k].end());
    const double hi = *std::max_element(in95[k].begin(), in95[k].end());
    const bool ok = lo >= 0.90 && hi <= 0.98 && conf_wrong[k] == 0;
    std::printf(
        "  consistency %-8s: inside the 95%% ellipsoid %.2f..%.2f over the sessions (target 0.90..0.98), "
        "%ld fused-certain states over 15 cm (target 0)%s\n",
        names[k], lo, hi, conf_wrong[k], ok ? "" : "  MISSED");
    missed += ok ? 0 : 1;
  }
  double mean_cost = 0.0;
  for (double c : cost) mean_cost += c;
  mean_cost /= static_cast<double>(std::max<std::size_t>(cost.size(), 1));
  const double p99_us = percentile(cost, 0.99), max_us = percentile(cost, 1.0);
  const bool cpu_ok = p99_us <= 2000.0 && mean_cost * 100.0 / 1e6 <= 0.15;
  std::printf(
      "  lagged CPU per IMU sample (with minus without it, wall on this machine): mean %.0f us = %.1f %% "
      "of a core at 100 Hz (target <= 15 %%), p99 %.0f us (target <= 2000), max %.0f us%s\n",
      mean_cost, mean_cost * 100.0 / 1e6 * 100.0, p99_us, max_us, cpu_ok ? "" : "  MISSED");
  missed += cpu_ok ? 0 : 1;
  return missed;
}

}  // namespace armtrack::bench
