// The orientation filter on the BROAD trials beside plain Madgwick (best gain of a sweep, and with the
// gyro bias averaged over the initial rest, which the VQF-like filter must not need).
#include <armtrack/estimator/orientation_filter.hpp>
#include <armtrack/imu/orientation.hpp>
#include <armtrack/imu/orientation_eval.hpp>
#include <armtrack/imu/raw_table.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench.hpp"

namespace armtrack::bench_imu {
namespace {

struct Trial {
  const char* file;
  const char* label;
  double target_total_deg;
  double target_incl_deg;  // <= 0: no target
};
constexpr Trial kTrials[] = {
    {"02_undisturbed_slow_rotation_B.csv.gz", "02 slow rotation", 0.6, 0.5},
    {"07_undisturbed_fast_rotation_B.csv.gz", "07 fast rotation", 1.5, 1.0},
    {"25_disturbed_tapping_B.csv.gz", "25 tapping", 1.6, -1.0},
};

// Latency compensation of B: half a sample period (armtrack orient's default), 1.75 ms at 285.714 Hz.
constexpr double kLeadS = 0.5 / 285.714;
imu::VqfParams default_params() {
  imu::VqfParams p;
  p.output_lead_s = kLeadS;
  return p;
}

struct Loaded {
  imu::RawImu imu;
  std::vector<Eigen::Quaterniond> ref;
  std::vector<bool> use;
  std::vector<bool> seen;  ///< the reference is there
  double ts = 0;
  Eigen::Vector3d rest_bias = Eigen::Vector3d::Zero();
  size_t first_moving = 0;
};

Loaded load(const std::string& path) {
  const imu::RawTable t = imu::read_table(path);
  Loaded l;
  l.imu = imu::raw_imu_from_table(t);
  const size_t n = l.imu.t.size();
  const size_t mv = t.require("moving"), qw = t.require("ref_qw"), qx = t.require("ref_qx"),
               qy = t.require("ref_qy"), qz = t.require("ref_qz");
  l.ref.resize(n);
  l.use.resize(n);
  l.seen.resize(n);
  size_t rest_n = 0;
  bool moved = false;
  for (size_t k = 0; k < n; ++k) {
    const double w = t.columns[qw][k];
    const bool ok = std::isfinite(w);
    l.ref[k] = ok ? Eigen::Quaterniond(w, t.columns[qx][k], t.columns[qy][k], t.columns[qz][k]).normalized()
                  : Eigen::Quaterniond::Identity();
    const bool moving = t.columns[mv][k] > 0.5;
    l.use[k] = ok && moving;
    l.seen[k] = ok;
    moved = moved || moving;
    if (!moved) {
      l.rest_bias += l.imu.gyr[k];
      ++rest_n;
      l.first_moving = k + 1;
    }
  }
  if (rest_n > 0) l.rest_bias /= static_cast<double>(rest_n);
  l.ts = (l.imu.t.back() - l.imu.t.front()) / static_cast<double>(n - 1);
  return l;
}

// `from`: the first sample given to the filter (earlier ones get the initial estimate, unscored when
// they are rest); started at the first moving sample, the filter never sees the initial rest.
std::vector<Eigen::Quaterniond> vqf_quaternions(const Loaded& l, const imu::VqfParams& p, size_t from = 0) {
  imu::VqfFilter f(l.ts, p);
  std::vector<Eigen::Quaterniond> q(l.imu.t.size());
  for (size_t k = from; k < q.size(); ++k) {
    f.update(l.imu.gyr[k], l.imu.acc[k]);
    q[k] = f.quat6d();
  }
  return q;
}

imu::OrientationErrors run_vqf(const Loaded& l, const imu::VqfParams& p, size_t from = 0) {
  return imu::orientation_errors(vqf_quaternions(l, p, from), l.ref, l.use, true);
}

// B's orientation through the estimator's gyro-aided orientation (what `armtrack fuse` does to an
// imu.csv's quaternions before fusing), causal and smoothed. Its defaults describe the simulator's
// sensor (the issue's: drift 0.8 / 0.8 / 2.5 deg, 3 s, plus 0.3 deg white; rates at their stamps);
// `for_b` describes this one: B's own error (about 0.1 deg tilt, 0.3 deg heading) and rates that are
// the mean over the interval before their stamp (B's half-sample lead says so).
std::pair<imu::OrientationErrors, imu::OrientationErrors> run_gyro_aided(
    const Loaded& l, const std::vector<Eigen::Quaterniond>& q, bool for_b) {
  std::vector<est::ImuMeasurement> m(q.size());
  for (size_t k = 0; k < q.size(); ++k) {
    m[k].t = l.imu.t[k];
    m[k].q_W_B = q[k];
    m[k].omega_B = l.imu.gyr[k];
  }
  est::OrientationFilterOptions o;
  if (for_b) {
    o.sensor_sigma_horizontal_rad = 0.1 * M_PI / 180;
    o.sensor_sigma_vertical_rad = 0.3 * M_PI / 180;
    o.rate_is_interval_mean = true;
  }
  auto filtered = m, smoothed = m;
  est::filter_orientations(filtered, o);
  est::smooth_orientations(smoothed, o);
  std::vector<Eigen::Quaterniond> qf(q.size()), qs(q.size());
  for (size_t k = 0; k < q.size(); ++k) {
    qf[k] = filtered[k].q_W_B;
    qs[k] = smoothed[k].q_W_B;
  }
  return {imu::orientation_errors(qf, l.ref, l.use, true), imu::orientation_errors(qs, l.ref, l.use, true)};
}

imu::OrientationErrors run_madgwick(const Loaded& l, double beta, bool rest_bias) {
  imu::MadgwickFilter f(l.ts, beta);
  if (rest_bias) f.set_bias(l.rest_bias);
  std::vector<Eigen::Quaterniond> q(l.imu.t.size());
  for (size_t k = 0; k < q.size(); ++k) {
    f.update(l.imu.gyr[k], l.imu.acc[k]);
    q[k] = f.quat();
  }
  return imu::orientation_errors(q, l.ref, l.use, true);
}

struct Best {
  imu::OrientationErrors e;
  double beta = 0;
};
Best best_madgwick(const Loaded& l, bool rest_bias) {
  static constexpr double kBetas[] = {0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2};
  Best b;
  b.e.total_deg = 1e9;
  for (double beta : kBetas) {
    const auto e = run_madgwick(l, beta, rest_bias);
    if (e.total_deg < b.e.total_deg) b = {e, beta};
  }
  return b;
}

/// Where the 6D error comes from: the gyro bias during the movement fitted to the optical reference
/// (constant bias, least squares over 2 s windows of strapdown integration), beside the initial
/// rest's average and the filter's own estimate; the vertical's spread in the sensor frame (the
/// bias along a vertical that never moves in the sensor frame cannot be learned from the
/// accelerometer); and the heading drift that the filter's bias error along the vertical predicts,
/// beside the drift measured against the reference.
struct Diagnosis {
  Eigen::Vector3d fitted = Eigen::Vector3d::Zero(), filter = Eigen::Vector3d::Zero();
  Eigen::Vector3d fitted_rest = Eigen::Vector3d::Zero();  ///< the same fit over the initial rest
  Eigen::Vector3d mean_vertical_B = Eigen::Vector3d::Zero();
  double predicted_drift_dps = 0, measured_drift_dps = 0, movement_s = 0;
};

Diagnosis diagnose(const Loaded& l, const imu::VqfParams& p) {
  Diagnosis d;
  const size_t n = l.imu.t.size();
  // Constant bias b over windows [k0, k1] where the reference is seen at both ends: the rotation
  // integrated from the raw rates, q, against the reference's, q_ref; q_true ~= Exp(-J b) q with
  // J = sum of the rotations to each sample times ts (frame of k0).
  // The same fit over the initial rest checks the method: it must give the rest's average.
  const size_t w = static_cast<size_t>(2.0 / l.ts);
  auto fit = [&](size_t from, size_t to, const std::vector<bool>& ok) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d B = Eigen::Vector3d::Zero();
    for (size_t k0 = from; k0 + w < to; k0 += w) {
      const size_t k1 = k0 + w;
      if (!ok[k0] || !ok[k1]) continue;
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
      for (size_t k = k0; k < k1; ++k) {
        J += q.toRotationMatrix() * l.ts;
        const double a = l.imu.gyr[k].norm() * l.ts;
        if (a > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a, l.imu.gyr[k].normalized()));
      }
      const Eigen::AngleAxisd r(l.ref[k0].conjugate() * l.ref[k1] * q.conjugate());
      const double angle = std::remainder(r.angle(), 2 * M_PI);
      A += J.transpose() * J;
      B -= J.transpose() * (angle * r.axis());
    }
    return Eigen::Vector3d(A.ldlt().solve(B));
  };
  d.fitted = fit(l.first_moving, n, l.use);
  d.fitted_rest = fit(0, l.first_moving, l.seen);
  // The filter's bias and heading error over the scored samples; the drift is the heading error's
  // least-squares slope in time.
  imu::VqfFilter f(l.ts, p);
  double st = 0, sh = 0, stt = 0, sth = 0, m = 0, h_prev = 0;
  bool first = true;
  for (size_t k = 0; k < n; ++k) {
    f.update(l.imu.gyr[k], l.imu.acc[k]);
    if (!l.use[k]) continue;
    Eigen::Quaterniond e = f.quat6d() * l.ref[k].conjugate();
    double h = 2 * std::atan2(e.z(), e.w());
    if (!first) h = h_prev + std::remainder(h - h_prev, 2 * M_PI);  // unwrapped
    first = false;
    h_prev = h;
    const double t = l.imu.t[k];
    st += t, sh += h, stt += t * t, sth += t * h, m += 1;
    d.filter += f.bias();
    d.mean_vertical_B += l.ref[k].conjugate() * Eigen::Vector3d::UnitZ();
  }
  if (m < 2) return d;
  d.filter /= m;
  d.mean_vertical_B /= m;
  d.measured_drift_dps = (m * sth - st * sh) / (m * stt - st * st) * 180 / M_PI;
  // Heading = rotation about the earth's vertical; a bias error e_B adds -e_B . z_B to its rate.
  d.predicted_drift_dps = -(d.filter - d.fitted).dot(d.mean_vertical_B) * 180 / M_PI;
  d.movement_s = m * l.ts;
  return d;
}

}  // namespace

// Coordinate descent over the filter's parameters, ONE set for all trials, objective the worst ratio
// of a figure to its target. Prints what it tried; used to choose VqfParams' defaults.
void tune(const std::string& broad_dir) {
  std::vector<Loaded> ls;
  for (const Trial& tr : kTrials) ls.push_back(load((std::filesystem::path(broad_dir) / tr.file).string()));
  auto objective = [&](const imu::VqfParams& p) {
    double worst = 0;
    for (size_t i = 0; i < ls.size(); ++i) {
      const auto e = run_vqf(ls[i], p);
      worst = std::max(worst, e.total_deg / kTrials[i].target_total_deg);
      // Starting in motion (no rest to learn from) counts too, with a lower weight.
      const auto c = run_vqf(ls[i], p, ls[i].first_moving);
      worst += 0.1 * c.total_deg / kTrials[i].target_total_deg;
      if (kTrials[i].target_incl_deg > 0)
        worst = std::max(worst, e.inclination_deg / kTrials[i].target_incl_deg);
    }
    return worst;
  };
  struct Knob {
    const char* name;
    double imu::VqfParams::*field;
    std::vector<double> values;
  };
  std::vector<Knob> knobs = {
      {"output_lead_s", &imu::VqfParams::output_lead_s, {0, 0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.008}},
      {"tau_acc_s", &imu::VqfParams::tau_acc_s, {1.5, 2, 2.5, 3, 4}},
      {"bias_sigma_motion_dps", &imu::VqfParams::bias_sigma_motion_dps, {0.03, 0.05, 0.1, 0.2, 0.4}},
      {"bias_sigma_init_dps", &imu::VqfParams::bias_sigma_init_dps, {0.2, 0.5, 1.0, 2.0}},
      {"bias_forgetting_time_s", &imu::VqfParams::bias_forgetting_time_s, {30, 100, 300, 1000}},
      {"bias_vertical_forgetting", &imu::VqfParams::bias_vertical_forgetting, {1e-5, 1e-4, 1e-3, 1e-2, 0.1}},
      {"bias_sigma_rest_dps", &imu::VqfParams::bias_sigma_rest_dps, {0.01, 0.03, 0.1}},
      {"rest_th_gyr_dps", &imu::VqfParams::rest_th_gyr_dps, {1, 2, 4}},
      {"rest_th_acc", &imu::VqfParams::rest_th_acc, {0.2, 0.5, 1.0}},
      {"rest_min_s", &imu::VqfParams::rest_min_s, {0.5, 1.5, 3}},
  };
  imu::VqfParams best = default_params();
  double best_obj = objective(best);
  std::printf("\ntuning: defaults -> worst ratio %.4f\n", best_obj);
  for (int pass = 0; pass < 2; ++pass)
    for (const Knob& k : knobs)
      for (double v : k.values) {
        imu::VqfParams p = best;
        p.*k.field = v;
        const double o = objective(p);
        if (o < best_obj - 1e-4) {
          best_obj = o;
          best = p;
          std::printf("  %s = %g -> %.4f\n", k.name, v, o);
        }
      }
  std::printf("tuned worst ratio %.4f\n", best_obj);
  for (size_t i = 0; i < ls.size(); ++i) {
    const auto e = run_vqf(ls[i], best);
    const auto c = run_vqf(ls[i], best, ls[i].first_moving);
    std::printf("  %s: total %.3f incl %.3f; started in motion: total %.3f incl %.3f\n", kTrials[i].label,
                e.total_deg, e.inclination_deg, c.total_deg, c.inclination_deg);
  }
}

int run_orientation(const std::string& broad_dir, bool sweep) {
  std::printf(
      "\nOrientation filter on BROAD (6D: gyro + accelerometer; RMS over the movement phase,\n"
      "constant heading offset removed; ONE parameter set for all trials)\n"
      "  A: VQF-like filter, published VQF defaults\n"
      "  B: the same + %.2f ms output latency compensation (half a sample; the armtrack orient default)\n"
      "  C: B started at the first moving sample (never sees the initial rest)\n"
      "  The bias is learned online (rest detector + motion updates); no rest averaging.\n\n",
      kLeadS * 1e3);
  std::printf("%-17s| %-21s| %-21s| %-12s| %-12s| %-12s|\n", "trial", "Madgwick best gain",
              "Madgwick+rest bias", "A", "B (scored)", "C");
  std::printf("%-17s| %-21s| %-21s| %-12s| %-12s| %-12s|\n", "", "total incl  beta", "total incl  beta",
              "total incl", "total incl", "total incl");
  int missed = 0;
  std::vector<Loaded> loaded;  // kept for the diagnosis below
  for (const Trial& tr : kTrials) {
    const std::string path = (std::filesystem::path(broad_dir) / tr.file).string();
    Loaded l;
    try {
      l = load(path);
    } catch (const std::exception& e) {
      std::printf("cannot read %s: %s\n", path.c_str(), e.what());
      return -1;
    }
    const auto a = run_vqf(l, imu::VqfParams{});
    const auto t0 = std::chrono::steady_clock::now();
    const auto b = run_vqf(l, default_params());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto c = run_vqf(l, default_params(), l.first_moving);
    const Best m = best_madgwick(l, false), mr = best_madgwick(l, true);
    const bool ok_total = b.total_deg <= tr.target_total_deg;
    const bool ok_incl = tr.target_incl_deg <= 0 || b.inclination_deg <= tr.target_incl_deg;
    missed += !ok_total + !ok_incl;
    char target[64];
    if (tr.target_incl_deg > 0)
      std::snprintf(target, sizeof target, "<=%.1f  <=%.1f", tr.target_total_deg, tr.target_incl_deg);
    else
      std::snprintf(target, sizeof target, "<=%.1f  -", tr.target_total_deg);
    std::printf(
        "%-17s| %5.2f %5.2f  %5.3f | %5.2f %5.2f  %5.3f | %5.2f %5.2f | %5.2f %5.2f | %5.2f %5.2f | target "
        "%s "
        "%s (B: %.0f ms, %zu samples)\n",
        tr.label, m.e.total_deg, m.e.inclination_deg, m.beta, mr.e.total_deg, mr.e.inclination_deg, mr.beta,
        a.total_deg, a.inclination_deg, b.total_deg, b.inclination_deg, c.total_deg, c.inclination_deg,
        target, ok_total && ok_incl ? "ok" : "MISSED", ms, l.imu.t.size());
    loaded.push_back(std::move(l));
  }
  std::printf(
      "\nB through the estimator's gyro-aided orientation (total / inclination, deg); defaults: the\n"
      "simulator's sensor model; set for B: B's error size, rates as interval means:\n");
  for (size_t i = 0; i < loaded.size(); ++i) {
    const auto q_b = vqf_quaternions(loaded[i], default_params());
    const auto b = imu::orientation_errors(q_b, loaded[i].ref, loaded[i].use, true);
    const auto [f, sm] = run_gyro_aided(loaded[i], q_b, false);
    const auto [fb, smb] = run_gyro_aided(loaded[i], q_b, true);
    std::printf(
        "%-17s| B %5.2f %5.2f | defaults: filtered %5.2f %5.2f, smoothed %5.2f %5.2f | set for B: filtered "
        "%5.2f %5.2f, smoothed %5.2f %5.2f\n",
        kTrials[i].label, b.total_deg, b.inclination_deg, f.total_deg, f.inclination_deg, sm.total_deg,
        sm.inclination_deg, fb.total_deg, fb.inclination_deg, smb.total_deg, smb.inclination_deg);
  }
  std::printf(
      "\nWhere the 6D error comes from (gyro bias in deg/s, sensor frame; 'fitted': a constant bias\n"
      "fitted to the optical reference over the movement, 2 s windows of strapdown integration):\n");
  std::printf("%-17s| %-23s| %-23s| %-23s| %-23s| %-9s| %-21s|\n", "trial", "fitted, movement",
              "fitted, initial rest", "average, initial rest", "filter (B), movement", "vertical",
              "heading drift deg/s");
  std::printf("%-17s| %-23s| %-23s| %-23s| %-23s| %-9s| %-21s|\n", "", "", "", "", "", "spread",
              "predicted measured");
  for (size_t i = 0; i < loaded.size(); ++i) {
    const Trial& tr = kTrials[i];
    const Loaded& l = loaded[i];
    const Diagnosis d = diagnose(l, default_params());
    const Eigen::Vector3d fit = d.fitted * 180 / M_PI, fit_rest = d.fitted_rest * 180 / M_PI,
                          rest = l.rest_bias * 180 / M_PI, flt = d.filter * 180 / M_PI;
    std::printf(
        "%-17s| %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f | %8.2f | "
        "%9.4f %9.4f  |\n",
        tr.label, fit.x(), fit.y(), fit.z(), fit_rest.x(), fit_rest.y(), fit_rest.z(), rest.x(), rest.y(),
        rest.z(), flt.x(), flt.y(), flt.z(), 1.0 - d.mean_vertical_B.norm(), d.predicted_drift_dps,
        d.measured_drift_dps);
  }
  std::printf(
      "  vertical spread: 1 - |mean of the vertical in the sensor frame|; near 0, the same sensor axis\n"
      "  stays vertical and the bias along it is unobservable without a magnetometer (it only turns the\n"
      "  heading). predicted: the drift that (fitted - filter) along the vertical gives; a linear drift\n"
      "  of D deg/s over T s is D*T/sqrt(12) deg RMS once the constant heading offset is removed.\n");
  if (sweep) tune(broad_dir);
  return missed;
}

}  // namespace armtrack::bench_imu
