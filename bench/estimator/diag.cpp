// armtrack-bench-estimator-diag: where the ekf-lm error comes from. Per IMU sample: the wrist error
// in the camera frame (x, y lateral, z depth), against the angle between the camera ray and the true
// upper arm (the conditioning of the length constraint), binned; a time series; and oracles (the
// per-frame ray-sphere roots with the measured and with the true orientation).
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/batch.hpp>
#include <armtrack/estimator/camera.hpp>
#include <armtrack/estimator/deterministic.hpp>
#include <armtrack/estimator/orientation_filter.hpp>
#include <armtrack/io/simulator.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace armtrack;

namespace {

struct Bin {
  double s2[3] = {0, 0, 0};
  double se[3] = {0, 0, 0};
  double n = 0;
  void add(const Eigen::Vector3d& e) {
    for (int i = 0; i < 3; ++i) {
      s2[i] += e[i] * e[i];
      se[i] += e[i];
    }
    n += 1;
  }
  void print(const char* label) const {
    if (n == 0) return;
    std::printf("  %-18s n=%5.0f  rms x %6.2f y %6.2f z %6.2f  mean x %6.2f y %6.2f z %6.2f cm\n", label, n,
                100 * std::sqrt(s2[0] / n), 100 * std::sqrt(s2[1] / n), 100 * std::sqrt(s2[2] / n),
                100 * se[0] / n, 100 * se[1] / n, 100 * se[2] / n);
  }
};

}  // namespace

int main(int argc, char** argv) {
  io::SimOptions o;
  o.duration_s = 30;
  est::TrackerOptions options;
  bool smooth = false, series = false, init_truth = false;
  double probe_window = 0.0;
  double step = 0.25, t_from = 0.0, t_to = 1e9;
  est::SmoothOptions so;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return std::stod(argv[++i]); };
    if (a == "--help") {
      std::printf(
          "usage: armtrack-bench-estimator-diag [--pattern P] [--duration S] [--seed N] [--occlusions]\n"
          "  [--offset S] [noise: --noise-free --no-pixel-noise --no-accel-noise --no-orient-noise "
          "--no-tilt\n"
          "  --no-heading-noise --no-white] [filter: --ekf --no-td --joint-td --tddelay S --no-eps "
          "--no-bias\n"
          "  --no-mirror --mirror M --margin C --blend --csigma M --px P] [--smooth --rts --mapc M --mapc0 "
          "M\n"
          "  --passes N --no-repair --repair M --init-truth] [orientation: --no-aid --etau S --stau S "
          "--gbias R] [--probe W] [--series --step S --from T --to "
          "T]\n"
          "Prints the ekf-lm wrist error in the camera frame (x, y lateral, z depth) binned by\n"
          "|cos(ray, upper arm)|, its consistency, and per-frame root oracles.\n"
          "--probe W: the batch MAP over the last W s of data only, every 0.37 s, its error at the newest\n"
          "sample (a causal estimate that re-linearises everything); with --init-truth started at the\n"
          "truth (no root to find): what the data up to t can give, a bound for any causal filter.\n");
      return 0;
    }
    if (a == "--pattern")
      o.pattern = *io::parse_sim_pattern(argv[++i]);
    else if (a == "--duration")
      o.duration_s = next();
    else if (a == "--seed")
      o.seed = static_cast<std::uint64_t>(next());
    else if (a == "--occlusions") {
      o.occlusions = true;
      o.outlier_fraction = 0.01;
    } else if (a == "--offset")
      o.time_offset_s = next();
    else if (a == "--no-orient-noise") {
      o.orient_gm_horizontal_deg = o.orient_gm_vertical_deg = o.orient_white_deg = 0;
    } else if (a == "--no-white")
      o.orient_white_deg = 0;
    else if (a == "--no-tilt")
      o.orient_gm_horizontal_deg = 0;
    else if (a == "--no-heading-noise")
      o.orient_gm_vertical_deg = 0;
    else if (a == "--no-accel-noise") {
      o.accel_noise_sigma = 0;
      o.accel_bias_max = 0;
    } else if (a == "--no-pixel-noise")
      o.pixel_sigma = 0;
    else if (a == "--noise-free")
      o = o.noise_free();
    else if (a == "--smooth")
      smooth = true;
    else if (a == "--series")
      series = true;
    else if (a == "--no-mirror")
      options.mirror_spawn_m = 0;
    else if (a == "--no-eps")
      options.ekf.estimate_orientation_error = false;
    else if (a == "--no-td")
      options.ekf.estimate_time_offset = false;
    else if (a == "--no-bias")
      options.ekf.estimate_bias = false;
    else if (a == "--csigma")
      options.lm.constraint_sigma_m = next();
    else if (a == "--rts")
      so.map = false;
    else if (a == "--mapc")
      so.map_options.constraint_sigma_m = next();
    else if (a == "--mapc0")
      so.map_options.constraint_sigma_start_m = next();
    else if (a == "--passes")
      so.map_options.passes = static_cast<int>(next());
    else if (a == "--step")
      step = next();
    else if (a == "--from")
      t_from = next();
    else if (a == "--to")
      t_to = next();
    else if (a == "--blend")
      options.blend_hypotheses = true;
    else if (a == "--mirror")
      options.mirror_spawn_m = next();
    else if (a == "--px")
      options.ekf.pixel_sigma_px = next();
    else if (a == "--osh")
      options.ekf.orient_sigma_horizontal_rad = next();
    else if (a == "--osv")
      options.ekf.orient_sigma_vertical_rad = next();
    else if (a == "--accel")
      options.ekf.accel_noise_mps2 = next();
    else if (a == "--probe")
      probe_window = next();
    else if (a == "--margin")
      options.init_decision_margin = next();
    else if (a == "--tddelay")
      options.time_offset_delay_s = next();
    else if (a == "--joint-td")
      options.separate_time_offset = false;
    else if (a == "--no-repair")
      so.map_options.repair_tangent_m = 0;
    else if (a == "--repair")
      so.map_options.repair_tangent_m = next();
    else if (a == "--init-truth")
      init_truth = true;
    else if (a == "--ekf")
      options.method = est::Method::kEkf;
    else if (a == "--no-aid")
      options.orientation.enabled = false;
    else if (a == "--etau")
      options.orientation.residual_tau_s = next();
    else if (a == "--stau")
      options.orientation.smoothed_residual_tau_s = next();
    else if (a == "--gbias")
      options.orientation.gyro_bias_sigma_rad_s = next();
    else {
      std::fprintf(stderr, "unknown %s\n", a.c_str());
      return 2;
    }
  }
  const auto sim = io::simulate(o);
  const auto& s = sim.session;
  auto result = est::fuse_session(s.imu, s.detections, s.camera, s.subject, options, smooth, so);
  if (init_truth && probe_window <= 0) {
    const std::size_t first = s.imu.size() - result.estimates.size();
    for (std::size_t k = 0; k < result.estimates.size(); ++k) {
      const std::size_t i = first + k;
      result.estimates[k].p_wrist_W = s.truth[i].p_wrist_W;
      const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < s.truth.size() ? i + 1 : i;
      result.estimates[k].v_wrist_W =
          (s.truth[b].p_wrist_W - s.truth[a].p_wrist_W) / (s.truth[b].t - s.truth[a].t);
    }
    const auto m =
        est::map_smooth(s.imu, first, s.detections, s.camera, s.subject, options.ekf, so.map_options,
                        o.time_offset_s > 0 ? -o.time_offset_s : 0.0, result.estimates);
    result.time_offset_s = m.time_offset_s;
  }
  std::printf("td estimate %.1f ms, stats fused %ld rejected %ld synthetic %ld reinit %ld\n",
              1000 * result.time_offset_s, result.stats.fused, result.stats.rejected, result.stats.synthetic,
              result.stats.reinitialisations);
  if (probe_window > 0) {
    // Fixed-lag oracle: the MAP over [t - W, t] only (data up to t), error of its last node.
    const std::size_t first = s.imu.size() - result.estimates.size();
    // The causal filter's orientation (what the tracker used), and its error model.
    std::vector<est::ImuMeasurement> imu_c = s.imu;
    est::EkfOptions ekf_c = options.ekf;
    if (options.orientation.enabled) {
      est::filter_orientations(imu_c, options.orientation);
      ekf_c.orient_tau_s = options.orientation.residual_tau_s;
    }
    double sum_map = 0, sum_filter = 0;
    int n = 0;
    for (double t = 1.0 + probe_window; t < o.duration_s; t += 0.37) {
      const std::size_t i1 = static_cast<std::size_t>(t * 100);
      const std::size_t i0 = static_cast<std::size_t>((t - probe_window) * 100);
      if (i0 < first) continue;
      std::vector<est::ArmEstimate> w(result.estimates.begin() + static_cast<long>(i0 - first),
                                      result.estimates.begin() + static_cast<long>(i1 - first + 1));
      if (init_truth)
        for (std::size_t k = 0; k < w.size(); ++k) {
          const std::size_t i = i0 + k;
          w[k].p_wrist_W = s.truth[i].p_wrist_W;
          w[k].v_wrist_W =
              (s.truth[i + 1].p_wrist_W - s.truth[i - 1].p_wrist_W) / (s.truth[i + 1].t - s.truth[i - 1].t);
        }
      std::vector<est::PixelDetection> dets;
      for (const auto& d : s.detections)
        if (d.t <= s.imu[i1].t) dets.push_back(d);
      est::map_smooth(imu_c, i0, dets, s.camera, s.subject, ekf_c, so.map_options, 0.0, w);
      const double em = (w.back().p_wrist_W - s.truth[i1].p_wrist_W).norm();
      const double ef = (result.estimates[i1 - first].p_wrist_W - s.truth[i1].p_wrist_W).norm();
      sum_map += em * em;
      sum_filter += ef * ef;
      ++n;
      if (series) std::printf("probe t %.2f map %.2f filter %.2f cm\n", t, 100 * em, 100 * ef);
    }
    std::printf("probe W %.2f s: fixed-lag MAP (last node) rmse %.2f cm, filter %.2f cm, n %d\n",
                probe_window, 100 * std::sqrt(sum_map / n), 100 * std::sqrt(sum_filter / n), n);
    return 0;
  }
  const Eigen::Vector3d c_W = est::camera_center_W(s.camera);
  Bin all, bins[5];
  const double edges[6] = {0, 0.1, 0.2, 0.35, 0.6, 1.01};
  double sw = 0, se2 = 0, nees[3] = {0, 0, 0};
  std::size_t j = 0;
  double next_print = 1.0;
  for (const auto& e : result.estimates) {
    while (j + 1 < s.truth.size() && s.truth[j + 1].t <= e.t + 1e-9) ++j;
    if (e.t < 1.0) continue;
    const auto& tr = s.truth[j];
    const Eigen::Vector3d err_C = s.camera.R_cw * (e.p_wrist_W - tr.p_wrist_W);
    const Eigen::Vector3d d = (tr.p_wrist_W - c_W).normalized();
    const Eigen::Vector3d u = (tr.p_elbow_W - tr.p_shoulder_W).normalized();
    const double c = std::abs(d.dot(u));
    all.add(err_C);
    {
      const Eigen::Matrix3d Pc = s.camera.R_cw * e.cov_wrist_W * s.camera.R_cw.transpose();
      for (int a = 0; a < 3; ++a) nees[a] += err_C[a] * err_C[a] / std::max(Pc(a, a), 1e-12);
    }
    for (int b = 0; b < 5; ++b)
      if (c >= edges[b] && c < edges[b + 1]) bins[b].add(err_C);
    sw += err_C.squaredNorm();
    se2 += (e.p_elbow_W - tr.p_elbow_W).squaredNorm();
    if (series && e.t >= next_print && e.t >= t_from && e.t <= t_to) {
      next_print += step;
      const Eigen::Matrix3d P_C = s.camera.R_cw * e.cov_wrist_W * s.camera.R_cw.transpose();
      std::printf(
          "t %6.2f |cos| %.3f errC %6.2f %6.2f %6.2f cm  sdC %5.2f %5.2f %5.2f  elbow %6.2f  rc %6.2f mode "
          "%d\n",
          e.t, c, 100 * err_C.x(), 100 * err_C.y(), 100 * err_C.z(), 100 * std::sqrt(P_C(0, 0)),
          100 * std::sqrt(P_C(1, 1)), 100 * std::sqrt(P_C(2, 2)), 100 * (e.p_elbow_W - tr.p_elbow_W).norm(),
          100 * e.constraint_residual_m, static_cast<int>(e.mode));
    }
  }
  std::printf("wrist rmse %.2f cm, elbow rmse %.2f cm\n", 100 * std::sqrt(sw / all.n),
              100 * std::sqrt(se2 / all.n));
  all.print("all (camera frame)");
  std::printf("  normalised squared error per camera axis (1 = consistent): %.1f %.1f %.1f\n",
              nees[0] / all.n, nees[1] / all.n, nees[2] / all.n);
  for (int b = 0; b < 5; ++b) {
    char label[64];
    std::snprintf(label, sizeof label, "|cos| %.2f-%.2f", edges[b], edges[b + 1]);
    bins[b].print(label);
  }
  // Oracles: per detection, the ray-sphere roots with measured / true forearm orientation; the root
  // nearest truth.
  Bin meas, truth_q;
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.detections.size(); ++i) {
    const auto& det = s.detections[i];
    const double te = sim.exposure_t[i];
    if (!det.uv_px || te < 1.0) continue;
    while (k + 1 < s.imu.size() && s.imu[k + 1].t <= te) ++k;
    const io::ArmPose pose = io::sim_arm_pose(o, te);
    const est::Ray ray = est::back_project(s.camera, *det.uv_px);
    for (int which = 0; which < 2; ++which) {
      const Eigen::Quaterniond q = which == 0 ? s.imu[k].q_W_B : Eigen::Quaterniond(pose.R_W_F);
      est::Ray er = ray;
      er.origin_W += q * Eigen::Vector3d(-s.subject.forearm_length, 0, 0);
      const auto hits =
          est::intersect_ray_sphere(er, s.subject.p_shoulder_W, s.subject.upper_arm_length, 0.05);
      if (hits.count == 0) continue;
      double best = 1e9;
      Eigen::Vector3d be = Eigen::Vector3d::Zero();
      for (int h = 0; h < hits.count; ++h) {
        const Eigen::Vector3d p = ray.origin_W + hits.lambda[h] * ray.dir_W;
        const Eigen::Vector3d eC = s.camera.R_cw * (p - pose.p_wrist_W);
        if (eC.norm() < best) {
          best = eC.norm();
          be = eC;
        }
      }
      (which == 0 ? meas : truth_q).add(be);
    }
  }
  std::printf("oracle per-frame roots (nearest truth):\n");
  meas.print("measured q");
  truth_q.print("true q");
  return 0;
}
