// The fixed-lag smoother's window problem (fixed_lag.hpp): cost, normal equations, Levenberg-
// Marquardt, marginal covariances and the marginalisation of the oldest node.
#include <armtrack/estimator/residuals/length_residual.hpp>
#include <armtrack/estimator/residuals/pixel_residual.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fixed_lag_impl.hpp"

namespace armtrack::est {
namespace {
using namespace detail;

// Huber loss of a squared whitened residual s (Ceres' HuberLoss): the cost term rho(s) / 2 and the
// weight rho'(s) that scales the residual's curvature and gradient (iteratively reweighted).
struct Huber {
  double half_cost, weight;
};
Huber huber(double s, double a) {
  if (s <= a * a) return {0.5 * s, 1.0};
  const double r = std::sqrt(s);
  return {0.5 * (2.0 * a * r - a * a), a / r};
}

// Pixel residual of a node: r (2), d r / d x_node (2 x 9), d r / d G (2 x 4).
bool pixel_terms(const Pixel& px, const NodeVec& x, const GlobalVec& G, Eigen::Vector2d& r,
                 Eigen::Matrix<double, 2, kNodeDim>* Ja, Eigen::Matrix<double, 2, kGlobalDim>* Jg) {
  const double* params[2] = {x.data(), G.data() + 3};
  if (!Ja) return px.residual->Evaluate(params, r.data(), nullptr);
  double J0[12], J1[2];
  double* jac[2] = {J0, J1};
  if (!px.residual->Evaluate(params, r.data(), jac)) return false;
  Ja->setZero();
  Ja->leftCols<6>() = Eigen::Map<const Eigen::Matrix<double, 2, 6, Eigen::RowMajor>>(J0);
  Jg->setZero();
  Jg->col(3) = Eigen::Map<const Eigen::Vector2d>(J1);
  return true;
}

// Length residual of a node: r (1), d r / d x_node (1 x 9).
double length_terms(const NodeData& d, const NodeVec& x, Eigen::Matrix<double, 1, kNodeDim>* Ja) {
  const double* params[2] = {x.data(), x.data() + 6};
  double r = 0.0;
  if (!Ja) {
    d.length->Evaluate(params, &r, nullptr);
    return r;
  }
  double J0[6], J1[3];
  double* jac[2] = {J0, J1};
  d.length->Evaluate(params, &r, jac);
  Ja->leftCols<6>() = Eigen::Map<const Eigen::Matrix<double, 1, 6>>(J0);
  Ja->rightCols<3>() = Eigen::Map<const Eigen::RowVector3d>(J1);
  return r;
}

Eigen::Matrix<double, 6, 1> inertial_residual(const NodeData& d, const NodeVec& x0, const NodeVec& x1,
                                              const GlobalVec& G) {
  Eigen::Matrix<double, 6, 1> r;
  const double* params[4] = {x0.data(), x1.data(), x0.data() + 6, G.data()};
  d.inertial->Evaluate(params, r.data(), nullptr);
  return r;
}

Eigen::Vector3d orientation_residual(const NodeData& d, const NodeVec& x0, const NodeVec& x1) {
  Eigen::Vector3d r;
  const double* params[2] = {x0.data() + 6, x1.data() + 6};
  d.orientation->Evaluate(params, r.data(), nullptr);
  return r;
}

PriorVec prior_point(const NodeVec& x0, const GlobalVec& G) {
  PriorVec y;
  y << x0, G;
  return y;
}

}  // namespace

std::array<bool, kNodeDim> FixedLagSmoother::Impl::node_mask() const {
  std::array<bool, kNodeDim> m{};
  m.fill(true);
  for (int i = 6; i < 9; ++i) m[static_cast<std::size_t>(i)] = ekf.estimate_orientation_error;
  return m;
}

std::array<bool, kGlobalDim> FixedLagSmoother::Impl::global_mask() const {
  return {ekf.estimate_bias, ekf.estimate_bias, ekf.estimate_bias, ekf.estimate_time_offset && td_released};
}

Prior FixedLagSmoother::Impl::initial_prior(const NodeVec& x0, const GlobalVec& G) const {
  PriorVec sigma;
  sigma << Eigen::Vector3d::Constant(ekf.init_position_sigma_m),
      Eigen::Vector3d::Constant(ekf.init_velocity_sigma_mps), sigma_e,
      Eigen::Vector3d::Constant(ekf.bias_sigma_mps2), ekf.time_offset_sigma0_s;
  Prior p;
  p.H = sigma.cwiseInverse().cwiseAbs2().asDiagonal();
  p.y_lin = prior_point(x0, G);
  return p;
}

void FixedLagSmoother::Impl::release_time_offset(Hypothesis& h) const {
  // td was held (identity rows in the prior): from now on its own prior, centred where it is.
  h.prior.H.row(12).setZero();
  h.prior.H.col(12).setZero();
  h.prior.H(12, 12) = 1.0 / (ekf.time_offset_sigma0_s * ekf.time_offset_sigma0_s);
  h.prior.g(12) = 0.0;
  h.prior.y_lin(12) = h.G(3);
}

void FixedLagSmoother::Impl::close_linear_residuals(NodeData& d, double dt) const {
  // Both residuals are linear (inertial_residual.hpp, orientation_process_residual.hpp): their
  // Jacobians, evaluated once here at any point, hold everywhere.
  d.inertial = std::make_shared<InertialResidual>(d.increment, q);
  d.orientation = std::make_shared<OrientationProcessResidual>(dt, ekf.orient_tau_s, sigma_e);
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  double r[6], J0[36], J1[36], J2[18], J3[18];
  {
    const double* params[4] = {zero, zero, zero, zero};
    double* jac[4] = {J0, J1, J2, J3};
    d.inertial->Evaluate(params, r, jac);
  }
  using RM6 = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>;
  using RM3 = Eigen::Map<const Eigen::Matrix<double, 6, 3, Eigen::RowMajor>>;
  d.Ia << RM6(J0), RM3(J2);
  d.Ib << RM6(J1), Eigen::Matrix<double, 6, 3>::Zero();
  d.Ig << RM3(J3), Eigen::Matrix<double, 6, 1>::Zero();
  double O0[9], O1[9];
  {
    const double* params[2] = {zero, zero};
    double* jac[2] = {O0, O1};
    d.orientation->Evaluate(params, r, jac);
  }
  using RM33 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
  d.Oa << Eigen::Matrix<double, 3, 6>::Zero(), RM33(O0);
  d.Ob << Eigen::Matrix<double, 3, 6>::Zero(), RM33(O1);
  if (!ekf.estimate_orientation_error) {  // the orientation residual is left out (eps held at 0)
    d.Oa.setZero();
    d.Ob.setZero();
  }
  d.Haa = d.Ia.transpose().lazyProduct(d.Ia) + d.Oa.transpose().lazyProduct(d.Oa);
  d.Hab = d.Ia.transpose().lazyProduct(d.Ib) + d.Oa.transpose().lazyProduct(d.Ob);
  d.Hbb = d.Ib.transpose().lazyProduct(d.Ib) + d.Ob.transpose().lazyProduct(d.Ob);
  d.HaG = d.Ia.transpose().lazyProduct(d.Ig);
  d.HbG = d.Ib.transpose().lazyProduct(d.Ig);
  d.HGG = d.Ig.transpose().lazyProduct(d.Ig);
}

double FixedLagSmoother::Impl::cost(const Hypothesis& h, const std::vector<NodeVec>& x,
                                    const GlobalVec& G) const {
  const PriorVec dy = prior_point(x[0], G) - h.prior.y_lin;
  double c = h.prior.c0 + h.prior.g.dot(dy) + 0.5 * dy.dot(h.prior.H * dy);
  for (std::size_t j = 0; j < data.size(); ++j) {
    const NodeData& d = data[j];
    if (d.closed) {
      c += 0.5 * inertial_residual(d, x[j], x[j + 1], G).squaredNorm();
      if (ekf.estimate_orientation_error) c += 0.5 * orientation_residual(d, x[j], x[j + 1]).squaredNorm();
    }
    const double rl = length_terms(d, x[j], nullptr);
    c += 0.5 * length_weight * rl * rl;
    for (const Pixel& px : d.pixels) {
      Eigen::Vector2d r;
      if (!pixel_terms(px, x[j], G, r, nullptr, nullptr)) return std::numeric_limits<double>::infinity();
      c += huber(r.squaredNorm(), o.robust_scale).half_cost;
    }
  }
  return c;
}

double FixedLagSmoother::Impl::linearize(Hypothesis& h) const {
  const std::size_t n = data.size();
  WindowSystem& S = h.system;
  S.resize(n);  // D, E and B are set below, node by node
  h.factored = false;
  const PriorVec dy = prior_point(h.x[0], h.G) - h.prior.y_lin;
  const PriorVec grad = h.prior.g + h.prior.H * dy;
  double c = h.prior.c0 + h.prior.g.dot(dy) + 0.5 * dy.dot(h.prior.H * dy);
  S.C() += h.prior.H.bottomRightCorner<kGlobalDim, kGlobalDim>();
  S.g(0) += grad.head<kNodeDim>();
  S.gG() += grad.tail<kGlobalDim>();
  for (std::size_t j = 0; j < n; ++j) {
    const NodeData& d = data[j];
    // The constant curvature of the linear residuals on both sides of the node (close_linear_residuals;
    // the sums in the order they were added one by one: the prior, Hbb of node j - 1, Haa of node j).
    if (j == 0) {
      S.D(0) = h.prior.H.topLeftCorner<kNodeDim, kNodeDim>();
      S.B(0) = h.prior.H.topRightCorner<kNodeDim, kGlobalDim>();
      if (d.closed) {
        S.D(0) += d.Haa;
        S.B(0) += d.HaG;
      }
    } else if (d.closed) {
      S.D(j) = d.D_linear;
      S.B(j) = d.B_linear;
    } else {
      S.D(j) = data[j - 1].Hbb;
      S.B(j) = data[j - 1].HbG;
    }
    if (d.closed)
      S.E(j) = d.Hab;
    else
      S.E(j).setZero();
    if (d.closed) {
      // The linear residuals: gradient J^T r.
      const Eigen::Matrix<double, 6, 1> r = inertial_residual(d, h.x[j], h.x[j + 1], h.G);
      c += 0.5 * r.squaredNorm();
      Eigen::Vector3d ro = Eigen::Vector3d::Zero();
      if (ekf.estimate_orientation_error) {
        ro = orientation_residual(d, h.x[j], h.x[j + 1]);
        c += 0.5 * ro.squaredNorm();
      }
      S.C() += d.HGG;
      S.g(j).noalias() += d.Ia.transpose() * r + d.Oa.transpose() * ro;
      S.g(j + 1).noalias() += d.Ib.transpose() * r + d.Ob.transpose() * ro;
      S.gG().noalias() += d.Ig.transpose() * r;
    }
    Eigen::Matrix<double, 1, kNodeDim> Jl;
    const Eigen::Matrix<double, 1, 1> rl(length_terms(d, h.x[j], &Jl));
    c += 0.5 * length_weight * rl(0) * rl(0);
    S.add<1>(j, rl, &Jl, nullptr, nullptr, length_weight);
    for (const Pixel& px : d.pixels) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, kNodeDim> Ja;
      Eigen::Matrix<double, 2, kGlobalDim> Jg;
      if (!pixel_terms(px, h.x[j], h.G, r, &Ja, &Jg)) continue;  // behind the camera: no information
      const Huber hu = huber(r.squaredNorm(), o.robust_scale);
      c += hu.half_cost;
      S.add<2>(j, r, &Ja, nullptr, &Jg, hu.weight);
    }
  }
  S.hold(node_mask(), global_mask());
  return c;
}

void FixedLagSmoother::Impl::solve(Hypothesis& h, int max_iterations) {
  ++stats.solves;
  if (o.gnc_sigma_factor > 1.0) {
    length_weight = 1.0 / (o.gnc_sigma_factor * o.gnc_sigma_factor);
    minimise(h, o.gnc_iterations);
    length_weight = 1.0;
  }
  h.cost = minimise(h, max_iterations);
  h.cov.assign(data.size(), std::nullopt);
}

double FixedLagSmoother::Impl::minimise(Hypothesis& h, int max_iterations) {
  // The last accepted step is not linearised again: the system stays the one a step before the solution
  // (within the convergence test's 10 um or 0.001 of cost of it, or one of max_iterations' steps), and
  // the marginal covariances are read from it undamped (node_covariance; the damped factor of the step
  // is not used: lambda diag(H) is large against the depth's information).
  double c = linearize(h);
  double lambda = 1e-4;
  std::vector<NodeVec>& dx = dx_scratch;
  GlobalVec dG;
  std::vector<NodeVec>& x_new = x_scratch;
  for (int it = 0; it < max_iterations; ++it) {
    ++stats.iterations;
    double c_new = c;
    bool accepted = false;
    while (lambda < 1e8) {
      if (h.system.solve(lambda, dx, dG)) {
        x_new = h.x;
        for (std::size_t j = 0; j < x_new.size(); ++j) x_new[j] += dx[j];
        c_new = cost(h, x_new, h.G + dG);
        if (c_new < c) {
          accepted = true;
          break;
        }
      }
      lambda *= 10.0;
    }
    if (!accepted) break;
    h.factored = false;  // the factor of a damped step
    lambda = std::max(lambda * 0.1, 1e-8);
    h.x.swap(x_new);
    h.G += dG;
    double step = 0.0;
    for (const NodeVec& d : dx) step = std::max(step, d.head<3>().lpNorm<Eigen::Infinity>());
    const double gain = c - c_new;
    c = c_new;
    if (gain < 1e-3 || step < 1e-5 || it + 1 == max_iterations) break;  // converged: 0.001 of cost, 10 um
    c = linearize(h);
  }
  return c;
}

const NodeMat& FixedLagSmoother::Impl::node_covariance(Hypothesis& h, std::size_t j) {
  if (!h.cov[j]) {
    if (!h.factored) h.factored = h.system.factor_undamped();
    h.cov[j] = h.factored ? h.system.node_covariance(j) : NodeMat::Identity();
  }
  return *h.cov[j];
}

void FixedLagSmoother::Impl::marginalise(Hypothesis& h) const {
  // The residuals touching node 0 (its prior, the inertial and orientation residuals to node 1, its
  // length and pixels), linearised here on (x0, x1, G) = 9 + 9 + 4 unknowns; node 0 is then
  // eliminated: H' = H_rr - H_r0 H_00^-1 H_0r, g' = g_r - H_r0 H_00^-1 g_0 (Schur complement).
  constexpr int kN = 2 * kNodeDim + kGlobalDim;
  using Mat = Eigen::Matrix<double, kN, kN>;
  using Vec = Eigen::Matrix<double, kN, 1>;
  Mat H = Mat::Zero();
  Vec g = Vec::Zero();
  double c = 0.0;
  const NodeData& d = data[0];
  const NodeVec &x0 = h.x[0], &x1 = h.x[1];
  const auto add = [&](const auto& J, const auto& r, double w) {
    H.noalias() += w * J.transpose() * J;
    g.noalias() += w * J.transpose() * r;
  };
  {  // the prior on (x0, G)
    const PriorVec dy = prior_point(x0, h.G) - h.prior.y_lin;
    const PriorVec grad = h.prior.g + h.prior.H * dy;
    c += h.prior.c0 + h.prior.g.dot(dy) + 0.5 * dy.dot(h.prior.H * dy);
    const std::array<int, kPriorDim> idx{0, 1, 2, 3, 4, 5, 6, 7, 8, 18, 19, 20, 21};
    for (int a = 0; a < kPriorDim; ++a) {
      g(idx[a]) += grad(a);
      for (int b = 0; b < kPriorDim; ++b) H(idx[a], idx[b]) += h.prior.H(a, b);
    }
  }
  {
    const Eigen::Matrix<double, 6, 1> r = inertial_residual(d, x0, x1, h.G);
    Eigen::Matrix<double, 6, kN> J;
    J << d.Ia, d.Ib, d.Ig;
    c += 0.5 * r.squaredNorm();
    add(J, r, 1.0);
  }
  if (ekf.estimate_orientation_error) {
    const Eigen::Vector3d r = orientation_residual(d, x0, x1);
    Eigen::Matrix<double, 3, kN> J;
    J << d.Oa, d.Ob, Eigen::Matrix<double, 3, kGlobalDim>::Zero();
    c += 0.5 * r.squaredNorm();
    add(J, r, 1.0);
  }
  {
    Eigen::Matrix<double, 1, kNodeDim> Jl;
    const Eigen::Matrix<double, 1, 1> r(length_terms(d, x0, &Jl));
    Eigen::Matrix<double, 1, kN> J = Eigen::Matrix<double, 1, kN>::Zero();
    J.leftCols<kNodeDim>() = Jl;
    c += 0.5 * r(0) * r(0);
    add(J, r, 1.0);
  }
  for (const Pixel& px : d.pixels) {
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, kNodeDim> Ja;
    Eigen::Matrix<double, 2, kGlobalDim> Jg;
    if (!pixel_terms(px, x0, h.G, r, &Ja, &Jg)) continue;
    const Huber hu = huber(r.squaredNorm(), o.robust_scale);
    Eigen::Matrix<double, 2, kN> J = Eigen::Matrix<double, 2, kN>::Zero();
    J.leftCols<kNodeDim>() = Ja;
    J.rightCols<kGlobalDim>() = Jg;
    c += hu.half_cost;
    add(J, r, hu.weight);
  }
  // Held unknowns: identity rows, no gradient (as in the window's solve).
  const auto nm = node_mask();
  const auto gm = global_mask();
  for (int i = 0; i < kN; ++i) {
    const bool free = i < 2 * kNodeDim ? nm[static_cast<std::size_t>(i % kNodeDim)]
                                       : gm[static_cast<std::size_t>(i - 2 * kNodeDim)];
    if (free) continue;
    H.row(i).setZero();
    H.col(i).setZero();
    H(i, i) = 1.0;
    g(i) = 0.0;
  }
  const Eigen::LLT<NodeMat> H00(H.topLeftCorner<kNodeDim, kNodeDim>());
  const Eigen::Matrix<double, kNodeDim, kPriorDim> K = H00.solve(H.topRightCorner<kNodeDim, kPriorDim>());
  const NodeVec g0 = g.head<kNodeDim>();
  Prior p;
  p.H = H.bottomRightCorner<kPriorDim, kPriorDim>() - H.topRightCorner<kNodeDim, kPriorDim>().transpose() * K;
  p.g = g.tail<kPriorDim>() - K.transpose() * g0;
  p.c0 = c - 0.5 * g0.dot(H00.solve(g0));
  p.y_lin = prior_point(x1, h.G);
  // Process noise of the globals over the interval now in the prior: the prior as a Gaussian (mean mu,
  // covariance P = H^-1), P's bias and td blocks grown, back to information form with the same minimum.
  const double T = d.increment.T;
  PriorMat P = p.H.ldlt().solve(PriorMat::Identity());
  const PriorVec mu = p.y_lin - P * p.g;
  const double c_min = p.c0 - 0.5 * p.g.dot(P * p.g);
  if (gm[0]) {
    const double phi = std::exp(-T / ekf.bias_tau_s);
    P.block<3, 3>(9, 9).diagonal().array() += ekf.bias_sigma_mps2 * ekf.bias_sigma_mps2 * (1.0 - phi * phi);
  }
  if (gm[3]) P(12, 12) += ekf.time_offset_walk_s_per_sqrt_s * ekf.time_offset_walk_s_per_sqrt_s * T;
  p.H = P.ldlt().solve(PriorMat::Identity());
  p.H = 0.5 * (p.H + p.H.transpose());
  p.g = p.H * (p.y_lin - mu);
  p.c0 = c_min + 0.5 * p.g.dot(P * p.g);
  h.prior = p;
  h.x.erase(h.x.begin());
  h.cov.pop_front();
}

}  // namespace armtrack::est
