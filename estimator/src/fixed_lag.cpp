// The fixed-lag smoother (fixed_lag.hpp): nodes, detections, the roots in play, the lagged output.
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/camera.hpp>
#include <armtrack/estimator/deterministic.hpp>
#include <armtrack/estimator/inertial.hpp>
#include <armtrack/estimator/residuals/length_residual.hpp>
#include <armtrack/estimator/residuals/pixel_residual.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fixed_lag_impl.hpp"

namespace armtrack::est {
namespace {
using namespace detail;

constexpr double kMaxFirstFixAge_s = 0.05;  // a first fix this much older than the IMU sample is stale

// Measured acceleration of the samples of a node from its time to t (linear between samples, as the
// tracker's prediction): the increment, or its part up to t.
InertialIncrement increment_to(const NodeData& d, double t) {
  InertialIncrement inc;
  const Sample* prev = &d.node;
  for (const Sample& s : d.after) {
    const double to = std::min(s.t, t);
    if (to <= prev->t) break;
    const double f = (to - prev->t) / (s.t - prev->t);
    const Eigen::Vector3d a_to = prev->a_W + f * (s.a_W - prev->a_W);
    const Eigen::Vector3d a_mean = 0.5 * (prev->a_W + a_to);
    inc.add(to - prev->t, a_mean, a_mean - gravity_W());
    if (s.t >= t) break;
    prev = &s;
  }
  return inc;
}

// The length constraint's geometry at a node: the elbow's along-ray offset c from the tangent point of
// its wrist's camera ray (direction dir_W), and the half separation h of the two roots, at c = +-h (0
// where the ray misses the upper-arm sphere). h depends on the ray and the forearm, not on the depth.
struct RootGeometry {
  double c = 0.0, h = 0.0;
  Eigen::Vector3d dir_W = Eigen::Vector3d::UnitZ();
};
RootGeometry root_geometry(const CameraModel& camera, const NodeData& d, const NodeVec& x,
                           const Subject& subject) {
  const Eigen::Vector3d p = x.head<3>();
  const Eigen::Vector3d u = d.node.q_W_B * Eigen::Vector3d(subject.forearm_length, 0.0, 0.0);
  const Eigen::Vector3d e = p - u + x.tail<3>().cross(u) - subject.p_shoulder_W;
  RootGeometry g;
  g.dir_W = (p - camera_center_W(camera)).normalized();
  g.c = e.dot(g.dir_W);
  const double perp2 = e.squaredNorm() - g.c * g.c;
  g.h = std::sqrt(std::max(0.0, subject.upper_arm_length * subject.upper_arm_length - perp2));
  return g;
}

}  // namespace

FixedLagSmoother::Impl::Impl(const CameraModel& c, const Subject& s, const EkfOptions& e,
                             const FixedLagOptions& opt)
    : camera(c), subject(s), ekf(e), o(opt) {
  ekf.estimate_orientation_error = ekf.estimate_orientation_error && o.orientation_error;
  if (o.orientation_tau_s > 0.0) ekf.orient_tau_s = o.orientation_tau_s;
  q = ekf.accel_noise_mps2 * ekf.accel_noise_mps2 / ekf.imu_rate_hz;
  sigma_e = {ekf.orient_sigma_horizontal_rad, ekf.orient_sigma_horizontal_rad, ekf.orient_sigma_vertical_rad};
}

void FixedLagSmoother::Impl::restart() {
  data.clear();
  has_out = false;
  handover_W.setZero();
  hyps.clear();
  rejections = 0;
  t_passage = -std::numeric_limits<double>::infinity();
  ++stats.restarts;
}

void FixedLagSmoother::Impl::start(const PixelDetection& det, const Sample& at) {
  data.clear();
  hyps.clear();
  NodeData d;
  d.node = at;
  d.length =
      std::make_shared<LengthResidual>(at.q_W_B * Eigen::Vector3d(subject.forearm_length, 0.0, 0.0),
                                       subject.p_shoulder_W, subject.upper_arm_length, o.constraint_sigma_m);
  data.push_back(std::move(d));
  t_start = at.t;
  td_released = ekf.estimate_time_offset && o.time_offset_delay_s <= 0.0;
  // The wrist on the pixel's ray, its elbow (eq. 16) on the same ray shifted by R (-L2, 0, 0), which
  // meets the upper-arm sphere (eq. 24) in up to two roots: each is a root in play (as the tracker's).
  const Ray ray = back_project(camera, *det.uv_px);
  Ray elbow_ray = ray;
  elbow_ray.origin_W += at.q_W_B * Eigen::Vector3d(-subject.forearm_length, 0.0, 0.0);
  RaySphereHits hits = intersect_ray_sphere(elbow_ray, subject.p_shoulder_W, subject.upper_arm_length,
                                            std::numeric_limits<double>::infinity());
  if (hits.count == 2 && hits.lambda[1] - hits.lambda[0] < o.merge_distance_m) {
    hits.lambda[0] = 0.5 * (hits.lambda[0] + hits.lambda[1]);
    hits.count = 1;
  }
  if (hits.count == 0) hits = {1, {2.0, 0.0}, true};  // the shoulder behind the camera: any depth
  for (int i = 0; i < hits.count; ++i) {
    Hypothesis h;
    NodeVec x0 = NodeVec::Zero();
    x0.head<3>() = ray.origin_W + hits.lambda[i] * ray.dir_W;
    h.x.push_back(x0);
    h.cov.push_back(std::nullopt);
    h.prior = initial_prior(x0, h.G);
    hyps.push_back(std::move(h));
  }
  t_question = at.t;
  rejections = 0;
  attach(det, true);
}

bool FixedLagSmoother::Impl::attach(const PixelDetection& det, bool first_fix) {
  if (!det.uv_px || data.empty()) return true;
  const double t_seen = det.t + hyps[0].G(3);
  if (!first_fix && t_seen > last->t) return false;  // the samples do not reach it yet
  const auto it = std::upper_bound(data.begin(), data.end(), t_seen,
                                   [](double t, const NodeData& d) { return t < d.node.t; });
  if (it == data.begin() && !first_fix) return true;  // older than the window: too late
  const std::size_t j =
      it == data.begin() ? 0 : static_cast<std::size_t>(std::distance(data.begin(), it) - 1);
  NodeData& d = data[j];
  const double tau = t_seen - d.node.t;
  const InertialIncrement part = increment_to(d, t_seen);
  const Eigen::Vector3d a_W = tau > 1e-4 ? Eigen::Vector3d(2.0 * part.alpha / (tau * tau)) : d.node.a_W;
  Pixel px;
  px.stamp = det.t;
  px.uv = *det.uv_px;
  px.residual = std::make_shared<PixelResidual>(camera, px.uv, ekf.pixel_sigma_px, det.t - d.node.t, a_W);
  if (!first_fix) {
    // eq. (23)'s role: a detection far from every root in play is a wild one.
    double best = std::numeric_limits<double>::infinity();
    for (const Hypothesis& h : hyps) {
      Eigen::Vector2d r;
      const double* params[2] = {h.x[j].data(), h.G.data() + 3};
      if (px.residual->Evaluate(params, r.data(), nullptr))
        best = std::min(best, r.norm() * ekf.pixel_sigma_px);
    }
    if (best > o.gate_px) {
      ++stats.rejected;
      if (++rejections >= o.reinit_after_rejections) restart();
      return true;
    }
    rejections = 0;
  }
  d.pixels.push_back(std::move(px));
  for (Hypothesis& h : hyps) h.cov[j].reset();
  return true;
}

void FixedLagSmoother::Impl::attach_pending() {
  std::vector<PixelDetection> keep;
  for (const PixelDetection& det : pending)
    if (data.empty() || !attach(det, false)) keep.push_back(det);
  pending.swap(keep);
}

void FixedLagSmoother::Impl::add_sample(const ImuMeasurement& imu) {
  const Sample s{imu.t, imu.q_W_B, world_acceleration(imu)};
  if (data.empty()) {
    last = s;
    // Not started: the newest detection at or just before this sample is the first fix.
    const PixelDetection* first = nullptr;
    for (const PixelDetection& det : pending)
      if (det.uv_px && det.t <= s.t && s.t - det.t <= kMaxFirstFixAge_s) first = &det;
    if (first) {
      const PixelDetection det = *first;
      start(det, s);
    }
    std::erase_if(pending, [&](const PixelDetection& det) { return det.t <= s.t; });
    return;
  }
  NodeData& d = data.back();
  const Sample& prev = d.after.empty() ? d.node : d.after.back();
  const Eigen::Vector3d a_mean = 0.5 * (prev.a_W + s.a_W);  // linear between samples (the tracker's)
  d.increment.add(s.t - prev.t, a_mean, a_mean - gravity_W());
  d.after.push_back(s);
  last = s;
  if (static_cast<int>(d.after.size()) >= o.node_stride) {
    close_node();
    attach_pending();
    if (!data.empty()) step();
  } else {
    attach_pending();
  }
}

void FixedLagSmoother::Impl::close_node() {
  NodeData& d = data.back();
  d.closed = true;
  close_linear_residuals(d, d.increment.T);
  if (data.size() >= 2) {
    const NodeData& prev = data[data.size() - 2];
    d.D_linear = prev.Hbb + d.Haa;
    d.B_linear = prev.HbG + d.HaG;
  }
  NodeData next;
  next.node = d.after.back();
  next.length =
      std::make_shared<LengthResidual>(next.node.q_W_B * Eigen::Vector3d(subject.forearm_length, 0.0, 0.0),
                                       subject.p_shoulder_W, subject.upper_arm_length, o.constraint_sigma_m);
  const double phi = std::exp(-d.increment.T / ekf.orient_tau_s);
  for (Hypothesis& h : hyps) {
    const NodeVec& x = h.x.back();
    NodeVec xn;
    xn.head<6>() = d.increment.predict(x.head<6>(), x.tail<3>(), h.G.head<3>());  // the inertial mean
    xn.tail<3>() = phi * x.tail<3>();
    h.x.push_back(xn);
    h.cov.push_back(std::nullopt);
  }
  data.push_back(std::move(next));
}

void FixedLagSmoother::Impl::step() {
  if (!td_released && ekf.estimate_time_offset && last->t - t_start >= o.time_offset_delay_s) {
    td_released = true;
    for (Hypothesis& h : hyps) release_time_offset(h);
  }
  for (Hypothesis& h : hyps) solve(h, o.max_iterations);
  settle();
  spawn_mirror();
  // The first fix's two roots: nothing is given out until one has won (at most max_undecided_s).
  const bool first_question =
      hyps.size() == 2 && t_question == t_start && last->t - t_start < o.max_undecided_s;
  if (!first_question) output(last->t - o.lag_s);
  const auto given_out = [&](const NodeData& d) {  // every sample of the node has been given out
    return t_out >= (d.closed && d.after.size() >= 2 ? d.after[d.after.size() - 2].t : d.node.t);
  };
  while (data.size() > 2 && data.back().node.t - data.front().node.t > o.window_s &&
         given_out(data.front())) {
    for (Hypothesis& h : hyps) marginalise(h);
    data.pop_front();
    ++stats.marginalised;
  }
}

void FixedLagSmoother::Impl::settle() {
  if (hyps.size() < 2) return;
  const Hypothesis &a = hyps[0], &b = hyps[1];
  double separation = 0.0;
  for (std::size_t j = 0; j < data.size(); ++j)
    if (data[j].node.t >= t_question)
      separation = std::max(separation, (a.x[j].head<3>() - b.x[j].head<3>()).norm());
  const double delta = b.cost - a.cost;  // > 0: the followed root is the likelier
  if (separation < o.merge_distance_m) {
    hyps.pop_back();  // one root after all: the passage may be tried again
    return;
  }
  const bool timeout = last->t - t_question > o.max_undecided_s;
  if (delta > o.decision_margin || (timeout && delta >= 0.0)) {
    hyps.pop_back();
    t_passage = t_question;
  } else if (delta < -o.decision_margin || timeout) {
    std::swap(hyps[0], hyps[1]);
    hyps.pop_back();
    t_passage = t_question;
    ++stats.switched;
  } else if (delta < -o.follow_margin) {
    // Still open, but the other root is now the likelier: follow it (the output hands over smoothly).
    std::swap(hyps[0], hyps[1]);
    ++stats.followed_other;
  }
}

void FixedLagSmoother::Impl::spawn_mirror() {
  if (hyps.empty() || o.tangent_m <= 0.0) return;
  const std::size_t n = data.size();
  std::vector<RootGeometry> g(n);
  for (std::size_t j = 0; j < n; ++j) g[j] = root_geometry(camera, data[j], hyps[0].x[j], subject);
  // Only once the roots are far enough apart to be two local minima of the window's cost (the length
  // residual's barrier between them grows as h^2 / (2 L1)).
  const double separation = 2.0 * g[n - 1].h;
  if (separation < o.spawn_separation_m) return;
  // The passage: the newest node where the two roots came nearest each other (a local minimum of h
  // below tangent_m) since the question last closed, or since the open one's passage. h is the ray's
  // and the forearm's, not the depth's: both roots in play see the same passages.
  const double after = hyps.size() == 2 ? t_question + o.passage_gap_s : t_passage;
  std::size_t m = n;
  for (std::size_t j = n - 1; j-- > 0;) {
    if (data[j].node.t <= after) break;
    if (g[j].h >= o.tangent_m) continue;
    if (m == n || g[j].h <= g[m].h)
      m = j;
    else if (g[j].h > g[m].h + 0.01)
      break;  // h rises again before it: m is the newest minimum
  }
  if (m == n || data[m].node.t <= after) return;
  if (data[m].node.t == t_tried && separation < 1.5 * tried_separation) return;
  if (hyps.size() == 2) {
    // A new passage while the last one is open: the roots swap only at passages, so the lineage kept
    // through the last one is settled as the likelier over all the data since (inertial and pixel),
    // and the new passage gets its own question (at most two roots in play: the cost stays bounded).
    if (hyps[1].cost < hyps[0].cost) {
      std::swap(hyps[0], hyps[1]);
      ++stats.switched;
    }
    hyps.pop_back();
    t_passage = t_question;
  }
  // The other root after the passage, at p + (c' - c) d: c' = -sign(c) max(|c|, h), the mirror of the
  // elbow's offset, or the other root where the followed estimate lies between them; velocity from the
  // differences of the offsets between neighbouring nodes.
  const Hypothesis& a = hyps[0];
  Hypothesis b = a;
  const double newest_sign = g[n - 1].c >= 0.0 ? 1.0 : -1.0;
  std::vector<Eigen::Vector3d> offset(n, Eigen::Vector3d::Zero());
  for (std::size_t j = m + 1; j < n; ++j) {
    const double sign = std::abs(g[j].c) > 1e-3 ? (g[j].c >= 0.0 ? 1.0 : -1.0) : newest_sign;
    const double c_other = -sign * std::max(std::abs(g[j].c), g[j].h);
    offset[j] = (c_other - g[j].c) * g[j].dir_W;
  }
  for (std::size_t j = m + 1; j < n; ++j) {
    const std::size_t lo = j - 1, hi = std::min(j + 1, n - 1);
    b.x[j].head<3>() += offset[j];
    b.x[j].segment<3>(3) += (offset[hi] - offset[lo]) / (data[hi].node.t - data[lo].node.t);
  }
  t_question = t_tried = data[m].node.t;
  tried_separation = separation;
  solve(b, 3 * o.max_iterations);
  hyps.push_back(std::move(b));
  ++stats.spawned;
}

ArmEstimate FixedLagSmoother::Impl::estimate_at(const Hypothesis& h, std::size_t j, const Sample& s) const {
  const NodeData& d = data[j];
  const NodeVec& x = h.x[j];
  StateVector xs = StateVector::Zero();
  xs.segment<6>(kIdxP) =
      s.t > d.node.t ? increment_to(d, s.t).predict(x.head<6>(), x.tail<3>(), h.G.head<3>()) : x.head<6>();
  xs.segment<3>(kIdxB) = h.G.head<3>();
  xs.segment<3>(kIdxE) = x.tail<3>();
  xs(kIdxTd) = h.G(3);
  ArmEstimate e;
  e.t = s.t;
  e.p_wrist_W = xs.segment<3>(kIdxP);
  e.v_wrist_W = xs.segment<3>(kIdxV);
  e.p_shoulder_W = subject.p_shoulder_W;
  e.p_elbow_W = elbow_estimate(subject, s.q_W_B, xs);
  e.constraint_residual_m = upper_arm_residual(subject, s.q_W_B, xs, nullptr);
  return e;
}

void FixedLagSmoother::Impl::output(double t_until) {
  if (hyps.empty() || !(t_until > t_out)) return;
  const std::size_t n = data.size();
  std::size_t j0 = n - 1;
  while (j0 > 0 && data[j0].node.t > t_out) --j0;
  for (std::size_t j = j0; j < n; ++j) {
    const NodeData& d = data[j];
    std::vector<const Sample*> samples{&d.node};
    const std::size_t own = d.closed ? d.after.size() - 1 : d.after.size();  // the last is the next node
    for (std::size_t i = 0; i < own; ++i) samples.push_back(&d.after[i]);
    for (const Sample* s : samples) {
      if (s->t == t_out && has_out) {
        // The window's present answer for the state given out last: where it moved (a root switched,
        // or a re-solve), the track hands over from what it showed instead of jumping.
        const ArmEstimate now = estimate_at(hyps[0], j, *s);
        handover_W = last_out_W - now.p_wrist_W;
      }
      if (s->t <= t_out || s->t > t_until) continue;
      ArmEstimate e = describe(j, *s);
      const double dt = has_out ? s->t - t_out : 0.0;
      // The hand-over fades with time constant handover_tau_s, at most max_handover_step_m per state.
      const double norm = handover_W.norm();
      if (norm > 0.0) {
        const double shrink =
            std::min(norm, std::min(o.max_handover_step_m, norm * (1.0 - std::exp(-dt / o.handover_tau_s))));
        handover_W *= (norm - shrink) / norm;
      }
      e.p_wrist_W += handover_W;
      e.p_elbow_W += handover_W;
      const Eigen::Matrix3d spread = handover_W * handover_W.transpose();
      e.cov_wrist_W += spread;
      e.cov_elbow_W += spread;
      e.angles = joint_angles(subject, e.p_shoulder_W, e.p_elbow_W, e.p_wrist_W);
      last_out_W = e.p_wrist_W;
      has_out = true;
      ready.push_back(e);
      t_out = s->t;
    }
  }
}

ArmEstimate FixedLagSmoother::Impl::describe(std::size_t j, const Sample& s) {
  Hypothesis& a = hyps[0];
  ArmEstimate e = estimate_at(a, j, s);
  const NodeMat& C = node_covariance(a, j);
  StateMatrix P = StateMatrix::Zero();
  const std::array<int, kNodeDim> idx{kIdxP,     kIdxP + 1, kIdxP + 2, kIdxV,    kIdxV + 1,
                                      kIdxV + 2, kIdxE,     kIdxE + 1, kIdxE + 2};
  for (int r = 0; r < kNodeDim; ++r)
    for (int c = 0; c < kNodeDim; ++c) P(idx[r], idx[c]) = C(r, c);
  e.cov_wrist_W = C.topLeftCorner<3, 3>();
  e.cov_elbow_W = elbow_covariance(subject, s.q_W_B, P, ekf);
  if (hyps.size() == 2 && s.t >= t_question) {
    // Undecided: the two roots' mixture (weights exp(-cost)) and its second moments, so that the
    // covariance spans both roots.
    Hypothesis& b = hyps[1];
    const double wb = 1.0 / (1.0 + std::exp(b.cost - a.cost));
    const ArmEstimate eb = estimate_at(b, j, s);
    const NodeMat& Cb = node_covariance(b, j);
    StateMatrix Pb = StateMatrix::Zero();
    for (int r = 0; r < kNodeDim; ++r)
      for (int c = 0; c < kNodeDim; ++c) Pb(idx[r], idx[c]) = Cb(r, c);
    // The position stays the followed root's (a blend would be a pose of neither root, and off the
    // truth by wb x their separation on exact data), the covariance is the mixture's about it.
    const ArmEstimate ea = e;
    const auto moment = [&](const Eigen::Vector3d& m, const Eigen::Vector3d& pa, const Eigen::Matrix3d& Ca,
                            const Eigen::Vector3d& pb, const Eigen::Matrix3d& Cbb) -> Eigen::Matrix3d {
      const Eigen::Vector3d da = pa - m, db = pb - m;
      return (1.0 - wb) * (Ca + da * da.transpose()) + wb * (Cbb + db * db.transpose());
    };
    e.cov_wrist_W = moment(e.p_wrist_W, ea.p_wrist_W, ea.cov_wrist_W, eb.p_wrist_W, Cb.topLeftCorner<3, 3>());
    e.cov_elbow_W = moment(e.p_elbow_W, ea.p_elbow_W, ea.cov_elbow_W, eb.p_elbow_W,
                           elbow_covariance(subject, s.q_W_B, Pb, ekf));
    e.ambiguous = true;
  }
  e.angles = joint_angles(subject, e.p_shoulder_W, e.p_elbow_W, e.p_wrist_W);
  // Mode: how near (before or after: the lagged state has seen both) the nearest detection is.
  double nearest = std::numeric_limits<double>::infinity();
  const double td = a.G(3), dt_prev = 1.0 / ekf.imu_rate_hz;
  const std::size_t lo = j > 8 ? j - 8 : 0, hi = std::min(data.size(), j + 9);
  for (std::size_t k = lo; k < hi; ++k)
    for (const Pixel& px : data[k].pixels) {
      const double t_seen = px.stamp + td;
      nearest = std::min(nearest, std::abs(t_seen - s.t));
      if (t_seen <= s.t && t_seen > s.t - dt_prev) e.vision_used = true;
    }
  e.mode = nearest <= 2.0 / 25.0           ? Mode::kFused
           : nearest <= o.inertial_after_s ? Mode::kOccluded
                                           : Mode::kInertial;
  return e;
}

FixedLagSmoother::FixedLagSmoother(const CameraModel& camera, const Subject& subject, const EkfOptions& ekf,
                                   FixedLagOptions options)
    : options_(options) {
  options_.lag_s = std::max(0.0, options_.lag_s);
  options_.node_stride = std::max(1, options_.node_stride);
  // The window must hold every node until it is given out (and a little data before it).
  const double node_s = options_.node_stride / ekf.imu_rate_hz;
  options_.window_s = std::max(options_.window_s, options_.lag_s + 2.0 * node_s);
  impl_ = std::make_unique<Impl>(camera, subject, ekf, options_);
}

FixedLagSmoother::~FixedLagSmoother() = default;
FixedLagSmoother::FixedLagSmoother(FixedLagSmoother&&) noexcept = default;
FixedLagSmoother& FixedLagSmoother::operator=(FixedLagSmoother&&) noexcept = default;

void FixedLagSmoother::feed_imu(const ImuMeasurement& imu) {
  if (impl_->last && imu.t <= impl_->last->t) return;
  impl_->add_sample(imu);
}

void FixedLagSmoother::feed_detection(const PixelDetection& detection) {
  Impl& m = *impl_;
  if (!detection.uv_px) return;  // an empty frame: nothing to fuse (the mode says how far the last one is)
  if (m.data.empty()) {
    if (m.last && detection.t <= m.last->t) {
      if (m.last->t - detection.t <= kMaxFirstFixAge_s) m.start(detection, *m.last);
      return;
    }
    m.pending.push_back(detection);
    return;
  }
  if (!m.attach(detection, false)) m.pending.push_back(detection);
}

void FixedLagSmoother::finish() {
  Impl& m = *impl_;
  if (m.hyps.empty() || !m.last) return;
  for (auto& h : m.hyps) m.solve(h, m.o.max_iterations);
  if (m.hyps.size() == 2 && m.hyps[1].cost < m.hyps[0].cost && m.t_out < m.t_question)
    std::swap(m.hyps[0], m.hyps[1]);
  m.output(m.last->t);
}

std::vector<ArmEstimate> FixedLagSmoother::take() {
  std::vector<ArmEstimate> out;
  out.swap(impl_->ready);
  return out;
}

FixedLagStats FixedLagSmoother::stats() const { return impl_->stats; }

double FixedLagSmoother::time_offset_s() const { return impl_->hyps.empty() ? 0.0 : impl_->hyps[0].G(3); }

int FixedLagSmoother::hypotheses() const { return static_cast<int>(impl_->hyps.size()); }

std::vector<ArmEstimate> FixedLagSmoother::window_estimates() const {
  std::vector<ArmEstimate> out;
  const Impl& m = *impl_;
  if (m.hyps.empty()) return out;
  for (std::size_t j = 0; j < m.data.size(); ++j) {
    const NodeData& d = m.data[j];
    out.push_back(m.estimate_at(m.hyps[0], j, d.node));
    const std::size_t own = d.closed ? d.after.size() - 1 : d.after.size();
    for (std::size_t i = 0; i < own; ++i) out.push_back(m.estimate_at(m.hyps[0], j, d.after[i]));
  }
  return out;
}

}  // namespace armtrack::est
