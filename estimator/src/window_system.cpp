// The fixed-lag window's normal equations (window_system.hpp): block tridiagonal with a 4-wide border.
#include "window_system.hpp"

#include <cmath>

namespace armtrack::est::detail {

void WindowSystem::reset(std::size_t n) {
  D_.assign(n, NodeMat::Zero());
  E_.assign(n, NodeMat::Zero());
  B_.assign(n, BorderMat::Zero());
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

// The inverse of the lower Cholesky factor of a 9 x 9 matrix, by hand (window_system.hpp: why); false
// when A is not positive definite.
bool inverse_cholesky(const NodeMat& A, NodeMat& Linv) {
  // Column by column, with each pivot's reciprocal computed once (a division costs 20 multiplications).
  NodeMat L = NodeMat::Zero();
  NodeVec inv_diag;
  for (int c = 0; c < kNodeDim; ++c) {
    double d = A(c, c);
    for (int k = 0; k < c; ++k) d -= L(c, k) * L(c, k);
    if (!(d > 0.0)) return false;  // also NaN
    const double l = std::sqrt(d);
    inv_diag(c) = 1.0 / l;
    L(c, c) = l;
    for (int r = c + 1; r < kNodeDim; ++r) {
      double s = A(r, c);
      for (int k = 0; k < c; ++k) s -= L(r, k) * L(c, k);
      L(r, c) = s * inv_diag(c);
    }
  }
  Linv.setZero();
  for (int c = 0; c < kNodeDim; ++c) {
    Linv(c, c) = inv_diag(c);
    for (int r = c + 1; r < kNodeDim; ++r) {
      double s = 0.0;
      for (int k = c; k < r; ++k) s -= L(r, k) * Linv(k, c);
      Linv(r, c) = s * inv_diag(r);
    }
  }
  return true;
}

}  // namespace

bool WindowSystem::solve(double lambda, std::vector<NodeVec>& dx, GlobalVec& dG) {
  const std::size_t n = D_.size();
  Linv_.resize(n);
  M_.resize(n);
  ZB_.resize(n);
  zr_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    NodeMat Dj = D_[j];
    Dj.diagonal() *= 1.0 + lambda;  // Marquardt: damping scaled by the curvature of each unknown
    NodeVec rhs = -g_[j];
    BorderMat rhsB = B_[j];
    if (j > 0) {
      // M_j = E_{j-1}^T L_{j-1}^-T: the sub-diagonal block of the Cholesky factor of A.
      M_[j] = E_[j - 1].transpose().lazyProduct(Linv_[j - 1].transpose());
      Dj.noalias() -= M_[j].lazyProduct(M_[j].transpose());
      rhs.noalias() -= M_[j].lazyProduct(zr_[j - 1]);
      rhsB.noalias() -= M_[j].lazyProduct(ZB_[j - 1]);
    }
    if (!inverse_cholesky(Dj, Linv_[j])) return false;
    zr_[j].noalias() = Linv_[j].lazyProduct(rhs);
    ZB_[j].noalias() = Linv_[j].lazyProduct(rhsB);
  }
  GlobalMat S = C_;
  S.diagonal() *= 1.0 + lambda;
  GlobalVec rG = -gG_;
  for (std::size_t j = 0; j < n; ++j) {
    S.noalias() -= ZB_[j].transpose().lazyProduct(ZB_[j]);
    rG.noalias() -= ZB_[j].transpose().lazyProduct(zr_[j]);
  }
  S_.compute(S);
  if (S_.info() != Eigen::Success) return false;
  dG = S_.solve(rG);
  dx.resize(n);
  for (std::size_t j = n; j-- > 0;) {
    NodeVec z = zr_[j];
    z.noalias() -= ZB_[j].lazyProduct(dG);
    if (j + 1 < n) z.noalias() -= M_[j + 1].transpose().lazyProduct(dx[j + 1]);
    dx[j].noalias() = Linv_[j].transpose().lazyProduct(z);
  }
  return dx.empty() || dx[0].allFinite();
}

NodeMat WindowSystem::node_covariance(std::size_t k) const {
  // (H^-1)_kk = (A^-1)_kk + Y_k S^-1 Y_k^T with Y = A^-1 B. (A^-1)_kk = sum_{i >= k} W_i^T W_i over the
  // blocks W_i = (L^-1)_{ik} of the inverse factor: W_k = L_k^-1, W_i = -L_i^-1 M_i W_{i-1}.
  const std::size_t n = Linv_.size();
  NodeMat W = Linv_[k];
  NodeMat Ainv = W.transpose().lazyProduct(W);
  for (std::size_t i = k + 1; i < n; ++i) {
    const NodeMat MW = M_[i].lazyProduct(W);
    W.noalias() = -Linv_[i].lazyProduct(MW);
    Ainv.noalias() += W.transpose().lazyProduct(W);
  }
  // Back substitution of L^-1 B down to node k.
  BorderMat Y = Linv_[n - 1].transpose().lazyProduct(ZB_[n - 1]);
  for (std::size_t i = n - 1; i-- > k;) {
    const BorderMat rhs = ZB_[i] - M_[i + 1].transpose().lazyProduct(Y);
    Y.noalias() = Linv_[i].transpose().lazyProduct(rhs);
  }
  return Ainv + Y.lazyProduct(S_.solve(Y.transpose()));
}

}  // namespace armtrack::est::detail
