// The fixed-lag window's normal equations (window_system.hpp): block tridiagonal with a 4-wide border.
#include "window_system.hpp"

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

bool WindowSystem::solve(double lambda, std::vector<NodeVec>& dx, GlobalVec& dG) {
  const std::size_t n = D_.size();
  L_.resize(n);
  M_.resize(n);
  ZB_.resize(n);
  std::vector<NodeVec> zr(n);
  for (std::size_t j = 0; j < n; ++j) {
    NodeMat Dj = D_[j];
    Dj.diagonal() *= 1.0 + lambda;  // Marquardt: damping scaled by the curvature of each unknown
    NodeVec rhs = -g_[j];
    BorderMat rhsB = B_[j];
    if (j > 0) {
      // M_j = E_{j-1}^T L_{j-1}^-T: the sub-diagonal block of the Cholesky factor of A.
      M_[j] = L_[j - 1].matrixL().solve(E_[j - 1]).transpose();
      Dj -= M_[j].lazyProduct(M_[j].transpose());
      rhs -= M_[j] * zr[j - 1];
      rhsB -= M_[j].lazyProduct(ZB_[j - 1]);
    }
    L_[j].compute(Dj);
    if (L_[j].info() != Eigen::Success) return false;
    zr[j] = L_[j].matrixL().solve(rhs);
    ZB_[j] = L_[j].matrixL().solve(rhsB);
  }
  GlobalMat S = C_;
  S.diagonal() *= 1.0 + lambda;
  GlobalVec rG = -gG_;
  for (std::size_t j = 0; j < n; ++j) {
    S -= ZB_[j].transpose().lazyProduct(ZB_[j]);
    rG -= ZB_[j].transpose() * zr[j];
  }
  S_.compute(S);
  if (S_.info() != Eigen::Success) return false;
  dG = S_.solve(rG);
  dx.resize(n);
  for (std::size_t j = n; j-- > 0;) {
    NodeVec z = zr[j] - ZB_[j] * dG;
    if (j + 1 < n) z -= M_[j + 1].transpose() * dx[j + 1];
    dx[j] = L_[j].matrixU().solve(z);
  }
  return dx.empty() || dx[0].allFinite();
}

NodeMat WindowSystem::node_covariance(std::size_t k) const {
  // (H^-1)_kk = (A^-1)_kk + Y_k S^-1 Y_k^T with Y = A^-1 B. (A^-1)_kk = sum_{i >= k} W_i^T W_i over the
  // blocks W_i = (L^-1)_{ik} of the inverse factor: W_k = L_k^-1, W_i = -L_i^-1 M_i W_{i-1}.
  const std::size_t n = L_.size();
  NodeMat W = L_[k].matrixL().solve(NodeMat::Identity());
  NodeMat Ainv = W.transpose().lazyProduct(W);
  for (std::size_t i = k + 1; i < n; ++i) {
    W = -L_[i].matrixL().solve(M_[i].lazyProduct(W));
    Ainv += W.transpose().lazyProduct(W);
  }
  BorderMat Y = L_[n - 1].matrixU().solve(ZB_[n - 1]);  // back substitution of L^-1 B down to node k
  for (std::size_t i = n - 1; i-- > k;)
    Y = L_[i].matrixU().solve(ZB_[i] - M_[i + 1].transpose().lazyProduct(Y));
  return Ainv + Y.lazyProduct(S_.solve(Y.transpose()));
}

}  // namespace armtrack::est::detail
