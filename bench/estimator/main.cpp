// armtrack-bench-estimator: the accuracy and speed figures of issue 3, beside the paper's
// (Tao, Hu, Zhou 2007, Tables 1-2: 3D RMSE from the per-axis mean/std, sqrt(sum(mean^2 + std^2))).
// Sessions come from the simulator library behind `armtrack sim` (io::simulate), 30 s each by
// default. Exits 1 when a target is missed.
#include "lagged.hpp"
#include "metrics.hpp"

#include <armtrack/estimator/batch.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/io/simulator.hpp>
#include <armtrack/live/options.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

namespace {
using namespace armtrack;

struct Paper {
  const char* circle;
  const char* rectangle;
};
// 3D RMSE (cm) of the paper's rows, from Tables 1 and 2 (real data, wrist).
constexpr Paper kPaperInertial{"191.6", "60.6"}, kPaperEkf{"61.0", "11.6"}, kPaperEkfLm{"2.6", "3.2"};

int g_missed = 0;

bench::Accuracy run(const io::SimResult& sim, est::Method method, bool smooth, double* offset = nullptr,
                    bool gyro_aided = true) {
  est::TrackerOptions options;
  options.method = method;
  options.orientation.enabled = gyro_aided;
  const auto& s = sim.session;
  const auto result = est::fuse_session(s.imu, s.detections, s.camera, s.subject, options, smooth);
  if (offset) *offset = result.time_offset_s;
  return bench::compare(result.estimates, s.truth, s.imu, 1.0);
}

// One table row; target_cm <= 0: no target. The target holds for the RMSE of wrist and elbow,
// p99_cm for their 99th percentile, and every IMU sample after the first second must have a state.
void row(const std::string& label, const bench::Accuracy& a, double target_cm, double p99_cm,
         const char* paper) {
  const bool ok = target_cm <= 0 ||
                  (a.wrist.rmse_m * 100 <= target_cm && a.elbow.rmse_m * 100 <= target_cm &&
                   (p99_cm <= 0 || std::max(a.wrist.p99_m, a.elbow.p99_m) * 100 <= p99_cm) && a.missing == 0);
  std::printf("  %-30s %7.2f %7.2f %7.2f %7.2f %5ld  %-16s %s\n", label.c_str(), a.wrist.rmse_m * 100,
              a.wrist.p99_m * 100, a.elbow.rmse_m * 100, a.elbow.p99_m * 100, a.missing,
              target_cm > 0 ? (std::string("<= ") + std::to_string(target_cm).substr(0, 3) +
                               (p99_cm > 0 ? ", p99 <= " + std::to_string(p99_cm).substr(0, 3) : ""))
                                  .c_str()
                            : "-",
              paper);
  if (target_cm > 0) {
    std::printf("%s", ok ? "" : "    ^ MISSED\n");
    g_missed += ok ? 0 : 1;
  }
}

void pattern_block(io::SimPattern pattern, double duration) {
  io::SimOptions o;
  o.pattern = pattern;
  o.duration_s = duration;
  const auto sim = io::simulate(o);
  const bool circle = pattern == io::SimPattern::kCircle, rect = pattern == io::SimPattern::kRectangle;
  const auto paper = [&](const Paper& p) { return circle ? p.circle : (rect ? p.rectangle : "-"); };
  const std::string name(io::sim_pattern_name(pattern));
  std::printf("%s (%.0f s, forearm IMU)\n", name.c_str(), duration);
  row("ekf-lm", run(sim, est::Method::kEkfLm, false), 2.0, 6.0, paper(kPaperEkfLm));
  row("ekf", run(sim, est::Method::kEkf, false), 0, 0, paper(kPaperEkf));
  row("inertial", run(sim, est::Method::kInertial, false), 0, 0, paper(kPaperInertial));
  row("ekf-lm --smooth", run(sim, est::Method::kEkfLm, true), 1.5, 0, "-");
  // The gain of the gyro-aided orientation (orientation_filter.hpp): the same with the sensor's as is.
  row("  orientation as measured", run(sim, est::Method::kEkfLm, false, nullptr, false), 0, 0, "-");
  row("  --smooth, as measured", run(sim, est::Method::kEkfLm, true, nullptr, false), 0, 0, "-");
  o.occlusions = true;
  o.outlier_fraction = 0.01;
  row("ekf-lm, occlusions + 1% wild", run(io::simulate(o), est::Method::kEkfLm, false), 2.3, 0, "-");
  o.occlusions = false;
  o.outlier_fraction = 0.0;
  o.time_offset_s = 0.04;
  double td = 0.0, td_smooth = 0.0;
  const auto late = io::simulate(o);
  row("ekf-lm, 40 ms camera offset", run(late, est::Method::kEkfLm, false, &td), 2.3, 0, "-");
  row("ekf-lm --smooth, 40 ms offset", run(late, est::Method::kEkfLm, true, &td_smooth), 0, 0, "-");
  // The tracker's offset: detections were seen at stamp + td; the simulator's: stamps are late by 40 ms.
  const double late_ms = -td * 1000.0;
  const bool ok = std::abs(late_ms - 40.0) <= 5.0;
  std::printf("    estimated camera lateness %.1f ms (true 40.0, target within 5 ms)%s; --smooth: %.1f ms\n",
              late_ms, ok ? "" : "  MISSED", -td_smooth * 1000.0);
  g_missed += ok ? 0 : 1;
}

void speed(double minutes) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kCircle;
  o.duration_s = minutes * 60.0;
  const auto dir =
      std::filesystem::temp_directory_path() / ("armtrack-bench-estimator-" + std::to_string(getpid()));
  io::write_session_folder(dir, io::simulate_session(o));
  // CPU time of this process (one thread): the machine is shared, wall time shows the others' load.
  const auto cpu = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = cpu();
  const io::SessionFolder s = io::read_session_folder(dir);
  const double c1 = cpu();
  est::TrackerOptions options;
  const auto result = est::fuse_session(s.imu, s.detections, s.camera, s.subject, options, false);
  const double c2 = cpu();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  std::filesystem::remove_all(dir);
  const double parse = c1 - c0, total = c2 - c0;
  const bool ok = total < 1.2;
  std::printf(
      "speed: %.0f-minute session, %zu IMU rows, %zu detections -> %zu states: CPU parse %.3f s + fuse "
      "(ekf-lm) %.3f s = %.3f s (%.0fx real time; target < 1.2 s; wall %.3f s on the shared machine)%s\n",
      minutes, s.imu.size(), s.detections.size(), result.estimates.size(), parse, total - parse, total,
      o.duration_s / total, wall, ok ? "" : "  MISSED");
  g_missed += ok ? 0 : 1;
  // The lagged track of the same session (armtrack fuse --lag 0.5), target < 3 s.
  options.lagged = true;
  const double l0 = cpu();
  const auto lagged = est::fuse_session(s.imu, s.detections, s.camera, s.subject, options, false);
  const double lag_cpu = cpu() - l0 + parse;
  const bool lag_ok = lag_cpu < 3.0;
  std::printf(
      "speed: the same with --lag 0.5: CPU parse + fuse %.3f s (%zu lagged states, %ld solves; target < "
      "3 s)%s\n",
      lag_cpu, lagged.lagged.size(), lagged.lagged_stats.solves, lag_ok ? "" : "  MISSED");
  g_missed += lag_ok ? 0 : 1;
}

// Issue #16 item 4: the deterministic method's wrist root on flexion (upper-arm IMU), seeds 1..n.
int flexion_seeds(int seeds, double duration_s) {
  double worst_rmse = 0.0, worst_p99 = 0.0;
  int over = 0;
  std::printf("  deterministic on flexion, seeds 1-%d (wrist rmse/p99 cm):", seeds);
  for (int seed = 1; seed <= seeds; ++seed) {
    io::SimOptions o;
    o.pattern = io::SimPattern::kFlexion;
    o.imu_segment = est::ImuSegment::kUpperArm;
    o.duration_s = duration_s;
    o.seed = static_cast<std::uint64_t>(seed);
    const auto a = run(io::simulate(o), est::Method::kDeterministic, false);
    std::printf(" %.1f/%.1f", a.wrist.rmse_m * 100, a.wrist.p99_m * 100);
    worst_rmse = std::max(worst_rmse, a.wrist.rmse_m);
    worst_p99 = std::max(worst_p99, a.wrist.p99_m);
    over += a.wrist.rmse_m > 0.04 || a.wrist.p99_m > 0.08 ? 1 : 0;
  }
  const bool ok = over == 0;
  std::printf("\n    worst wrist %.2f cm, p99 %.2f cm, %d session(s) over (target <= 4, p99 <= 8)%s\n",
              worst_rmse * 100, worst_p99 * 100, over, ok ? "" : "  MISSED");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  double duration = 30.0;
  std::string pattern;
  double lag = 0.5;
  int64_t lag_seeds = 5;
  bool lag_only = false;
  bool flexion_only = false;
  live::Options opts("armtrack-bench-estimator",
                     "Sim sessions at the issue's noise, fused by every method; prints the table and exits 1 "
                     "when a target is missed. Error analysis (camera-frame axes, conditioning bins, "
                     "oracles): armtrack-bench-estimator-diag --help.");
  opts.add("duration", duration, "seconds per sim session (also the positional DURATION_S)");
  opts.add("pattern", pattern,
           "circle, rectangle or reach: that forearm pattern only (no flexion, no speed test); empty = all");
  opts.add("lag", lag, "the fixed-lag track's L, s (its block: seeds x circle/rectangle/reach)");
  opts.add("lag-seeds", lag_seeds, "seeds per pattern in the fixed-lag block (0: no block)");
  opts.add("lag-only", lag_only, "only the fixed-lag block");
  opts.add("flexion-only", flexion_only, "only the deterministic method on flexion, seeds 1-15");
  opts.allow_positionals("[DURATION_S]");
  if (const auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  if (opts.positionals().size() > 1) {
    std::fprintf(stderr, "armtrack-bench-estimator: expected at most one DURATION_S, got %zu arguments\n",
                 opts.positionals().size());
    return 2;
  }
  if (!opts.positionals().empty()) {
    const std::string& text = opts.positionals()[0];
    char* end = nullptr;
    duration = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0') {
      std::fprintf(stderr, "armtrack-bench-estimator: DURATION_S: expected seconds, got '%s'\n",
                   text.c_str());
      return 2;
    }
  }
  if (!(duration > 1.0)) {
    std::fprintf(stderr, "armtrack-bench-estimator: expected a duration above 1 s, got %g\n", duration);
    return 2;
  }
  std::vector<io::SimPattern> patterns = {io::SimPattern::kCircle, io::SimPattern::kRectangle,
                                          io::SimPattern::kReach};
  bool flexion = true;
  if (!pattern.empty()) {
    const auto p = io::parse_sim_pattern(pattern);
    if (!p || *p == io::SimPattern::kFlexion || *p == io::SimPattern::kFeeding) {
      std::fprintf(stderr,
                   "armtrack-bench-estimator: expected --pattern circle, rectangle or reach, got %s\n",
                   pattern.c_str());
      return 2;
    }
    patterns = {*p};
    flexion = false;
  }
  if (flexion_only) {
    const int missed = flexion_seeds(15, duration);
    std::printf("%d target(s) missed\n", missed);
    return missed == 0 ? 0 : 1;
  }
  if (lag_only) {
    const int missed = bench::lagged_block(static_cast<int>(lag_seeds), duration, lag);
    std::printf("%d target(s) missed\n", missed);
    return missed == 0 ? 0 : 1;
  }
  std::printf(
      "armtrack-bench-estimator: sim sessions at the issue's noise; errors in cm after the first second\n");
  std::printf("  %-30s %7s %7s %7s %7s %5s  %-16s %s\n", "method", "wrist", "p99", "elbow", "p99", "miss",
              "target (cm)", "paper wrist (cm)");
  for (const auto p : patterns) pattern_block(p, duration);
  if (!flexion) {
    std::printf("%d target(s) missed\n", g_missed);
    return g_missed == 0 ? 0 : 1;
  }
  io::SimOptions o;
  o.pattern = io::SimPattern::kFlexion;
  o.imu_segment = est::ImuSegment::kUpperArm;
  o.duration_s = duration;
  std::printf("flexion (%.0f s, upper-arm IMU)\n", duration);
  const auto det = run(io::simulate(o), est::Method::kDeterministic, false);
  row("deterministic", det, 0, 0, "elbow ~2, wrist 4-6");
  const bool ok = det.elbow.rmse_m <= 0.015 && det.wrist.rmse_m <= 0.04 && det.missing == 0;
  std::printf("    target elbow <= 1.5, wrist <= 4.0%s\n", ok ? "" : "  MISSED");
  g_missed += ok ? 0 : 1;
  g_missed += flexion_seeds(15, duration);
  speed(10.0);
  if (lag_seeds > 0) g_missed += bench::lagged_block(static_cast<int>(lag_seeds), duration, lag);
  std::printf("%d target(s) missed\n", g_missed);
  return g_missed == 0 ? 0 : 1;
}
