// The tracker facade: arrival-order inputs, snapshots and re-propagation for late detections,
// initialisation on the two roots of the first fix, estimates per IMU sample.
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/tracker.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace armtrack::est {

Tracker::Tracker(const CameraModel& camera, const Subject& subject, TrackerOptions options)
    : camera_(camera), subject_(subject), options_(options), orientation_filter_(options.orientation) {
  if (options_.record_for_smoother) options_.history_s = 0.0;  // snapshots would copy the record
  if (options_.orientation.enabled) options_.ekf.orient_tau_s = options_.orientation.residual_tau_s;
  core_.deterministic = DeterministicSolver(options_.deterministic);
  if (options_.lagged && options_.method != Method::kDeterministic) {
    FixedLagOptions lag = options_.fixed_lag;
    lag.time_offset_delay_s = options_.time_offset_delay_s;
    lagged_.emplace(camera_, subject_, options_.ekf, lag);
  }
}

void Tracker::initialize(Core& core, const PixelDetection& det, const Eigen::Quaterniond& q_W_B) {
  // The wrist is on the pixel's ray; its elbow (eq. 16) then lies on the same ray shifted by
  // R (-L2, 0, 0), which meets the upper-arm sphere (eq. 24) in up to two roots. Both are filtered
  // until the init window has shown which one the motion agrees with.
  const Ray ray = back_project(camera_, *det.uv_px);
  Ray elbow_ray = ray;
  elbow_ray.origin_W += q_W_B * Eigen::Vector3d(-subject_.forearm_length, 0.0, 0.0);
  RaySphereHits hits = intersect_ray_sphere(elbow_ray, subject_.p_shoulder_W, subject_.upper_arm_length,
                                            std::numeric_limits<double>::infinity());
  if (hits.count == 2 && hits.lambda[1] - hits.lambda[0] < 0.03) {
    hits.lambda[0] = 0.5 * (hits.lambda[0] + hits.lambda[1]);
    hits.count = 1;
  }
  if (hits.count == 0) hits = {1, {2.0, 0.0}, true};  // shoulder behind the camera: any depth
  EkfOptions hyp_options = options_.ekf;
  double td0 = 0.0;
  if (separate_td()) {
    hyp_options.estimate_time_offset = false;  // held at the companion's value
    if (core.td_ekf) td0 = core.td_ekf->time_offset_s();
    EkfOptions companion_options = options_.ekf;
    companion_options.time_offset_delay_s = options_.time_offset_delay_s;
    WristEkf companion(companion_options);
    companion.initialize(det.t, ray.origin_W + hits.lambda[0] * ray.dir_W, Eigen::Vector3d::Zero(), td0);
    core.td_ekf = companion;
  }
  for (int i = 0; i < hits.count; ++i) {
    Hypothesis h{WristEkf(hyp_options), 0.0, {}, -1};
    h.ekf.initialize(det.t, ray.origin_W + hits.lambda[i] * ray.dir_W, Eigen::Vector3d::Zero(), td0);
    if (options_.record_for_smoother) {
      const EkfState& s = h.ekf.state();
      h.nodes.push_back({det.t, -1, Eigen::Vector3d::Zero(), s.x, s.x, s.P, s.P});
    }
    core.hyps.push_back(std::move(h));
  }
  core.best = 0;
  core.decided = core.hyps.size() == 1;
  core.t_init = det.t;
  core.t_split = det.t;
  core.z1 = det;
  core.z2.reset();
  core.misses = core.rejections = 0;
  core.t_last_fused = det.t;
  core.mode = Mode::kFused;
  core.vision_used = true;
}

ArmEstimate Tracker::make_estimate(const Core& core, const ImuMeasurement& imu) const {
  const EkfState& s = core.hyps[core.best].ekf.state();
  ArmEstimate e;
  e.t = imu.t;
  e.p_wrist_W = s.x.segment<3>(kIdxP);
  e.v_wrist_W = s.x.segment<3>(kIdxV);
  e.cov_wrist_W = s.P.block<3, 3>(kIdxP, kIdxP);
  e.cov_elbow_W = elbow_covariance(subject_, imu.q_W_B, s.P, options_.ekf);
  StateVector x_out = s.x;
  if (core.hyps.size() == 2) {
    // Two roots not yet told apart: the reported point is the likelier root (or, blended, the
    // mixture mean, weights exp(-cost / 2)); its covariances are the mixture's second moments about
    // that point, so that they span both roots instead of betting on one of them.
    const Hypothesis &a = core.hyps[0], &b = core.hyps[1];
    const double wa = 1.0 / (1.0 + std::exp(-0.5 * (b.cost - a.cost)));
    if (core.decided && options_.blend_hypotheses) {
      x_out.segment<3>(kIdxP) = wa * a.ekf.p_W() + (1.0 - wa) * b.ekf.p_W();
      x_out.segment<3>(kIdxV) = wa * a.ekf.v_W() + (1.0 - wa) * b.ekf.v_W();
    }
    const Eigen::Vector3d m_wrist = x_out.segment<3>(kIdxP),
                          m_elbow = elbow_estimate(subject_, imu.q_W_B, x_out);
    e.cov_wrist_W.setZero();
    e.cov_elbow_W.setZero();
    for (const Hypothesis* h : {&a, &b}) {
      const double w = h == &a ? wa : 1.0 - wa;
      const EkfState& hs = h->ekf.state();
      const Eigen::Vector3d dw = hs.x.segment<3>(kIdxP) - m_wrist;
      const Eigen::Vector3d de = elbow_estimate(subject_, imu.q_W_B, hs.x) - m_elbow;
      e.cov_wrist_W += w * (hs.P.block<3, 3>(kIdxP, kIdxP) + dw * dw.transpose());
      e.cov_elbow_W += w * (elbow_covariance(subject_, imu.q_W_B, hs.P, options_.ekf) + de * de.transpose());
    }
    e.p_wrist_W = m_wrist;
    e.v_wrist_W = x_out.segment<3>(kIdxV);
    e.ambiguous = true;
  }
  e.p_elbow_W = elbow_estimate(subject_, imu.q_W_B, x_out);  // eq. (16), orientation error removed
  e.p_shoulder_W = subject_.p_shoulder_W;
  e.angles = joint_angles(subject_, e.p_shoulder_W, e.p_elbow_W, e.p_wrist_W);
  e.mode = options_.method == Method::kInertial && core.decided ? Mode::kInertial : core.mode;
  e.vision_used = core.vision_used;
  e.outlier_rejected = core.outlier_rejected;
  e.constraint_residual_m = upper_arm_residual(subject_, imu.q_W_B, s.x, nullptr);
  return e;
}

std::optional<ArmEstimate> Tracker::deterministic_estimate(const Core& core,
                                                           const ImuMeasurement& imu) const {
  const auto p_wrist_W = core.deterministic.wrist_between_frames(subject_, imu.q_W_B, imu.t);
  if (!p_wrist_W) return std::nullopt;
  ArmEstimate e;
  e.t = imu.t;
  e.p_shoulder_W = subject_.p_shoulder_W;
  e.p_elbow_W = elbow_from_upper_arm_imu(subject_, imu.q_W_B);  // eq. (8)
  e.p_wrist_W = *p_wrist_W;
  // The hinge side of the sensor gives the forearm's direction even with a straight elbow.
  const Eigen::Vector3d hint_W = imu.q_W_B * forearm_direction_B(subject_.side, 0.5 * 3.141592653589793);
  e.angles = joint_angles(subject_, e.p_shoulder_W, e.p_elbow_W, e.p_wrist_W, hint_W);
  if (const auto& fix = core.deterministic.last()) {
    e.cov_elbow_W = fix->cov_elbow_W;
    e.cov_wrist_W = fix->cov_wrist_W;
  }
  e.mode = Mode::kDeterministic;
  e.vision_used = core.deterministic.last() && core.deterministic.last()->t > imu.t - 0.011;
  return e;
}

std::optional<ArmEstimate> Tracker::feed_imu(const ImuMeasurement& raw) {
  if (core_.last_imu && raw.t <= core_.last_imu->t) return std::nullopt;
  ++stats_.imu_samples;
  const ImuMeasurement imu = orientation_filter_.correct(raw);
  if (lagged_) lagged_->feed_imu(imu);
  if (!options_.causal) {
    core_.last_imu = imu;  // arrival order is still checked against it
    return std::nullopt;
  }
  auto estimate = process_imu(core_, imu);
  if (options_.history_s > 0.0) {
    snapshots_.push_back({imu.t, core_});
    imu_buffer_.push_back(imu);
    if (estimate) recent_.push_back(*estimate);
    trim_history();
  }
  return estimate;
}

bool Tracker::feed_detection(const PixelDetection& detection) {
  ++stats_.detections;
  if (lagged_) lagged_->feed_detection(detection);
  if (!options_.causal) return true;
  const double t_last = core_.last_imu ? core_.last_imu->t : -std::numeric_limits<double>::infinity();
  const auto by_time = [](const PixelDetection& a, const PixelDetection& b) { return a.t < b.t; };
  if (detection.t >= t_last) {  // in sequence: equal times count as after the IMU sample
    process_detection(core_, detection);
    if (options_.history_s > 0.0)
      det_buffer_.insert(std::upper_bound(det_buffer_.begin(), det_buffer_.end(), detection, by_time),
                         detection);
    return true;
  }
  // Late: rewind to the last snapshot strictly before it and re-propagate everything after.
  auto it = std::lower_bound(snapshots_.begin(), snapshots_.end(), detection.t,
                             [](const Snapshot& s, double t) { return s.t < t; });
  if (it == snapshots_.begin()) {
    ++stats_.too_late;
    return false;
  }
  ++stats_.late;
  det_buffer_.insert(std::upper_bound(det_buffer_.begin(), det_buffer_.end(), detection, by_time), detection);
  replay_from(static_cast<std::size_t>(std::distance(snapshots_.begin(), it) - 1));
  return true;
}

void Tracker::replay_from(std::size_t j) {
  core_ = snapshots_[j].core;
  const double t0 = snapshots_[j].t;
  while (!recent_.empty() && recent_.back().t > t0) recent_.pop_back();
  auto d = std::upper_bound(det_buffer_.begin(), det_buffer_.end(), t0,
                            [](double t, const PixelDetection& p) { return t < p.t; });
  std::size_t i = j + 1;
  while (i < imu_buffer_.size() || d != det_buffer_.end()) {
    if (i < imu_buffer_.size() && (d == det_buffer_.end() || imu_buffer_[i].t <= d->t)) {
      if (auto estimate = process_imu(core_, imu_buffer_[i])) recent_.push_back(*estimate);
      snapshots_[i].core = core_;
      ++i;
    } else {
      process_detection(core_, *d);
      ++d;
    }
  }
}

void Tracker::trim_history() {
  const double t_min = snapshots_.back().t - options_.history_s;
  while (snapshots_.size() > 1 && snapshots_.front().t < t_min) {
    snapshots_.pop_front();
    imu_buffer_.pop_front();
  }
  while (!recent_.empty() && recent_.front().t < snapshots_.front().t) recent_.pop_front();
  while (!det_buffer_.empty() && det_buffer_.front().t < snapshots_.front().t) det_buffer_.pop_front();
}

bool Tracker::separate_td() const {
  return options_.separate_time_offset && options_.method == Method::kEkfLm &&
         options_.ekf.estimate_time_offset;
}

double Tracker::time_offset_s() const {
  if (core_.td_ekf) return core_.td_ekf->time_offset_s();
  return core_.hyps.empty() ? 0.0 : core_.hyps[core_.best].ekf.time_offset_s();
}

std::vector<ArmEstimate> Tracker::take_lagged() {
  return lagged_ ? lagged_->take() : std::vector<ArmEstimate>{};
}

void Tracker::finish_lagged() {
  if (lagged_) lagged_->finish();
}

TrackerStats Tracker::stats() const {
  TrackerStats s = stats_;
  s.fused = core_.counts.fused;
  s.rejected = core_.counts.rejected;
  s.synthetic = core_.counts.synthetic;
  s.reinitialisations = core_.counts.reinitialisations;
  return s;
}

std::vector<std::vector<FilterNode>> Tracker::filter_segments() const {
  std::vector<std::vector<FilterNode>> segments = core_.closed_segments;
  if (!core_.hyps.empty()) segments.push_back(core_.hyps[core_.best].nodes);
  return segments;
}

}  // namespace armtrack::est
