// The fixed-lag window's normal equations (window_system.hpp): block tridiagonal with a 4-wide border.
#include "window_system.hpp"

#include <cmath>

namespace armtrack::est::detail {

void WindowSystem::resize(std::size_t n) {
  D_.resize(n);
  E_.resize(n);
  B_.resize(n);
  g_.assign(n, NodeVec::Zero());
  C_.setZero();
  gG_.setZero();
}

void WindowSystem::hold(const std::array<bool, kNodeDim>& node_mask,
                        const std::array<bool, kGlobalDim>& global_mask) {
  for (int i = 0; i < kNodeDim; ++i) {
    if (node_mask[static_cast<std::size_t>(i)]) continue;
    for (std::size_t j = 0; j < D_.size(); ++j) {
      D_[j].row(i).setZero();
      D_[j].col(i).setZero();
      D_[j](i, i) = 1.0;
      E_[j].row(i).setZero();
      E_[j].col(i).setZero();
      B_[j].row(i).setZero();
      g_[j](i) = 0.0;
    }
  }
  for (int i = 0; i < kGlobalDim; ++i) {
    if (global_mask[static_cast<std::size_t>(i)]) continue;
    for (auto& b : B_) b.col(i).setZero();
    C_.row(i).setZero();
    C_.col(i).setZero();
    C_(i, i) = 1.0;
    gG_(i) = 0.0;
  }
}

namespace {

// Every product below is written out on the blocks' column-major storage, with the factor kept
// transposed (U_j = L_j^-T, upper triangular, and M_j^T) so that each coefficient is a dot product of two
// contiguous columns: the triangles' zeros are skipped (half the multiplications of L^-1 products) and
// only the lower triangle of the symmetric D_j - M_j M_j^T is formed (all the Cholesky factor reads).
// Eigen's fixed-size 9 x 9 products are not inlined and not vectorised at this odd size: the hand loops
// measured about twice as fast. Results agree with the plain products to rounding.
constexpr int kN = kNodeDim;
constexpr int kG = kGlobalDim;

inline double dot(const double* a, const double* b, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += a[k] * b[k];
  return s;
}

// U = L^-T for the lower Cholesky factor L of a 9 x 9 matrix (only its lower triangle is read), by hand
// (window_system.hpp: why); false when A is not positive definite. Every loop is unrolled (GCC's
// pragma): the short inner loops' bounds are then constants and their overhead is gone (measured:
// less than half the instructions, the lagged fuse 13 % faster; the same operations in the same order).
// Unrolling the factor's other loops the same way measured slower.
bool inverse_cholesky(const NodeMat& A, NodeMat& U) {
  // Column by column, with each pivot's reciprocal computed once (a division costs 20 multiplications).
  // Lt = L^T: column c of Lt is row c of L, contiguous.
  NodeMat Lt;
  double* lt = Lt.data();
  const double* a = A.data();
  NodeVec inv_diag;
#pragma GCC unroll 9
  for (int c = 0; c < kN; ++c) {
    const double* lc = lt + kN * c;
    double d = a[c + kN * c];
#pragma GCC unroll 9
    for (int k = 0; k < c; ++k) d -= lc[k] * lc[k];
    if (!(d > 0.0)) return false;  // also NaN
    const double l = std::sqrt(d);
    inv_diag(c) = 1.0 / l;
    lt[c + kN * c] = l;
#pragma GCC unroll 9
    for (int r = c + 1; r < kN; ++r) {
      const double* lr = lt + kN * r;
      double s = a[r + kN * c];
#pragma GCC unroll 9
      for (int k = 0; k < c; ++k) s -= lr[k] * lc[k];
      lt[c + kN * r] = s * inv_diag(c);
    }
  }
  // L^-1 (r, c) = -sum_{c <= k < r} L(r, k) L^-1(k, c) / L(r, r), stored as U(c, r).
  U.setZero();
  double* u = U.data();
#pragma GCC unroll 9
  for (int c = 0; c < kN; ++c) {
    u[c + kN * c] = inv_diag(c);
#pragma GCC unroll 9
    for (int r = c + 1; r < kN; ++r) {
      const double* lr = lt + kN * r;
      double s = 0.0;
#pragma GCC unroll 9
      for (int k = c; k < r; ++k) s -= lr[k] * u[c + kN * k];
      u[c + kN * r] = s * inv_diag(r);
    }
  }
  return true;
}

}  // namespace

bool WindowSystem::factor(double lambda, bool with_gradient) {
  const std::size_t n = D_.size();
  U_.resize(n);
  Mt_.resize(n);
  ZB_.resize(n);
  zr_.resize(n);
  NodeMat Dj;
  NodeVec rhs;
  BorderMat rhsB;
  for (std::size_t j = 0; j < n; ++j) {
    Dj = D_[j];
    Dj.diagonal() *= 1.0 + lambda;  // Marquardt: damping scaled by the curvature of each unknown
    rhs = -g_[j];
    rhsB = B_[j];
    double* dj = Dj.data();
    double* rb = rhsB.data();
    if (j > 0) {
      // M_j = E_{j-1}^T L_{j-1}^-T: the sub-diagonal block of the Cholesky factor of A. Stored as
      // M_j^T(c, r) = M_j(r, c) = sum_{k <= c} E(k, r) U(k, c).
      const double* e = E_[j - 1].data();
      const double* u = U_[j - 1].data();
      double* mt = Mt_[j].data();
      // The linear residuals give E_j = [X 0; Y Z] with zero (p, v) x eps block (the orientation residual
      // is on eps alone, the inertial one's Jacobian on eps_{j+1} is zero): then M_j's eps rows are zero
      // left of column 6, and every product that reaches them sums columns 6..8 only (the terms left
      // out are exact zeros). Checked, not assumed.
      const int k0 = E_[j - 1].block<6, 3>(0, 6).isZero(0.0) ? 6 : 0;  // where M_j's eps rows start
      for (int r = 0; r < kN; ++r) {
        const int from = r < 6 ? 0 : k0;
        for (int c = 0; c < from; ++c) mt[c + kN * r] = 0.0;
        for (int c = from; c < kN; ++c)
          mt[c + kN * r] = dot(e + kN * r + from, u + kN * c + from, c + 1 - from);
      }
      const double* zp = zr_[j - 1].data();
      const double* zbp = ZB_[j - 1].data();
      for (int r = 0; r < kN; ++r) {
        const int from = r < 6 ? 0 : k0;
        const double* mr = mt + kN * r + from;
        const int len = kN - from;
        for (int c = 0; c <= r; ++c) dj[r + kN * c] -= dot(mr, mt + kN * c + from, len);
        if (with_gradient) rhs(r) -= dot(mr, zp + from, len);
        for (int b = 0; b < kG; ++b) rb[r + kN * b] -= dot(mr, zbp + kN * b + from, len);
      }
    }
    if (!inverse_cholesky(Dj, U_[j])) return false;
    // zr_j = L_j^-1 rhs, ZB_j = L_j^-1 rhsB: row r of L^-1 is column r of U, nonzero up to r.
    const double* u = U_[j].data();
    double* zo = zr_[j].data();
    double* zbo = ZB_[j].data();
    for (int r = 0; r < kN; ++r) {
      const double* ur = u + kN * r;
      if (with_gradient) zo[r] = dot(ur, rhs.data(), r + 1);
      for (int b = 0; b < kG; ++b) zbo[r + kN * b] = dot(ur, rb + kN * b, r + 1);
    }
  }
  GlobalMat S = C_;
  S.diagonal() *= 1.0 + lambda;
  GlobalVec rG = -gG_;
  for (std::size_t j = 0; j < n; ++j) {
    const double* zb = ZB_[j].data();
    const double* z = zr_[j].data();
    for (int a = 0; a < kG; ++a) {
      for (int b = 0; b <= a; ++b) S(a, b) -= dot(zb + kN * a, zb + kN * b, kN);
      if (with_gradient) rG(a) -= dot(zb + kN * a, z, kN);
    }
  }
  for (int a = 0; a < kG; ++a)
    for (int b = a + 1; b < kG; ++b) S(a, b) = S(b, a);
  S_.compute(S);
  rG_ = rG;
  return S_.info() == Eigen::Success;
}

bool WindowSystem::solve(double lambda, std::vector<NodeVec>& dx, GlobalVec& dG) {
  if (!factor(lambda, true)) return false;
  const std::size_t n = D_.size();
  dG = S_.solve(rG_);
  dx.resize(n);
  for (std::size_t j = n; j-- > 0;) {
    // dx_j = L_j^-T (zr_j - ZB_j dG - M_{j+1}^T dx_{j+1}); L_j^-T = U_j, upper triangular.
    NodeVec z = zr_[j];
    z.noalias() -= ZB_[j].lazyProduct(dG);
    if (j + 1 < n) {
      const double* mt = Mt_[j + 1].data();
      const double* xn = dx[j + 1].data();
      for (int r = 0; r < kN; ++r) {
        double s = 0.0;
        for (int k = 0; k < kN; ++k) s += mt[r + kN * k] * xn[k];
        z(r) -= s;
      }
    }
    const double* u = U_[j].data();
    for (int r = 0; r < kN; ++r) {
      double s = 0.0;
      for (int k = r; k < kN; ++k) s += u[r + kN * k] * z(k);
      dx[j](r) = s;
    }
  }
  return dx.empty() || dx[0].allFinite();
}

NodeMat WindowSystem::node_covariance(std::size_t k) const {
  // (H^-1)_kk = (A^-1)_kk + Y_k S^-1 Y_k^T with Y = A^-1 B. (A^-1)_kk = sum_{i >= k} W_i^T W_i over the
  // blocks W_i = (L^-1)_{ik} of the inverse factor: W_k = L_k^-1, W_i = -L_i^-1 M_i W_{i-1}.
  const std::size_t n = U_.size();
  NodeMat W = U_[k].transpose();
  NodeMat Ainv = W.transpose().lazyProduct(W);
  for (std::size_t i = k + 1; i < n; ++i) {
    const NodeMat MW = Mt_[i].transpose().lazyProduct(W);
    W.noalias() = -U_[i].transpose().lazyProduct(MW);
    Ainv.noalias() += W.transpose().lazyProduct(W);
  }
  // Back substitution of L^-1 B down to node k.
  BorderMat Y = U_[n - 1].lazyProduct(ZB_[n - 1]);
  for (std::size_t i = n - 1; i-- > k;) {
    const BorderMat rhs = ZB_[i] - Mt_[i + 1].lazyProduct(Y);
    Y.noalias() = U_[i].lazyProduct(rhs);
  }
  return Ainv + Y.lazyProduct(S_.solve(Y.transpose()));
}

}  // namespace armtrack::est::detail
