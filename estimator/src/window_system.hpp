#pragma once
// Internal: the normal equations of the fixed-lag smoother's window (fixed_lag.hpp) and their solve.
//
// Unknowns: per node x_j = (p, v, eps) (9), then the globals G = (bias, td) (4). Every residual of the
// window touches one node, two consecutive nodes, and/or the globals, so
//   H = [A B; B^T C],  A block-tridiagonal (9 x 9 blocks D_j, E_j = block (j, j+1)), B (9 x 4 per node).
// Solve by the block Cholesky factor of A (diagonal L_j, sub-diagonal M_j = E_{j-1}^T L_{j-1}^-T),
// then the 4 x 4 Schur complement of the globals S = C - (L^-1 B)^T (L^-1 B): O(n) in the nodes,
// about 4,000 flops per node, against O(n^3) dense or Ceres' sparse Cholesky with its per-solve set-up.
// The diagonal factors are kept as their inverses, transposed (U_j = L_j^-T, by hand, inverse_cholesky):
// every use is then a product, where Eigen's triangular solves with a matrix right-hand side go through
// its blocked GEMM kernels and cost several times more at 9 x 9 (measured: 3/4 of the solve). The
// products are hand loops over contiguous columns (window_system.cpp: why).
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <vector>

namespace armtrack::est::detail {

inline constexpr int kNodeDim = 9;    ///< p, v, eps
inline constexpr int kGlobalDim = 4;  ///< bias (3), td (1)
using NodeVec = Eigen::Matrix<double, kNodeDim, 1>;
using NodeMat = Eigen::Matrix<double, kNodeDim, kNodeDim>;
using BorderMat = Eigen::Matrix<double, kNodeDim, kGlobalDim>;
using GlobalVec = Eigen::Matrix<double, kGlobalDim, 1>;
using GlobalMat = Eigen::Matrix<double, kGlobalDim, kGlobalDim>;

class WindowSystem {
 public:
  /// Sizes the system for n nodes and zeroes the gradients and C only: the caller sets every D_j, E_j
  /// and B_j (spares zeroing what is overwritten).
  void resize(std::size_t n);
  std::size_t nodes() const { return D_.size(); }

  /// Adds a residual block r (m rows) with Jacobians Ja (node j), Jb (node j + 1) and Jg (globals), each
  /// optional (nullptr), times the weight w (robust loss): H += w J^T J, g += w J^T r.
  template <int M>
  void add(std::size_t j, const Eigen::Matrix<double, M, 1>& r, const Eigen::Matrix<double, M, kNodeDim>* Ja,
           const Eigen::Matrix<double, M, kNodeDim>* Jb, const Eigen::Matrix<double, M, kGlobalDim>* Jg,
           double w = 1.0) {
    // lazyProduct: coefficient-based products (Eigen's blocked GEMM costs more at these sizes).
    if (Ja) {
      const Eigen::Matrix<double, kNodeDim, M> JaT = w * Ja->transpose();
      D_[j] += JaT.lazyProduct(*Ja);
      g_[j] += JaT * r;
      if (Jb) E_[j] += JaT.lazyProduct(*Jb);
      if (Jg) B_[j] += JaT.lazyProduct(*Jg);
    }
    if (Jb) {
      const Eigen::Matrix<double, kNodeDim, M> JbT = w * Jb->transpose();
      D_[j + 1] += JbT.lazyProduct(*Jb);
      g_[j + 1] += JbT * r;
      if (Jg) B_[j + 1] += JbT.lazyProduct(*Jg);
    }
    if (Jg) {
      const Eigen::Matrix<double, kGlobalDim, M> JgT = w * Jg->transpose();
      C_ += JgT.lazyProduct(*Jg);
      gG_ += JgT * r;
    }
  }
  /// Direct access for precomputed (constant) blocks and the prior.
  NodeMat& D(std::size_t j) { return D_[j]; }
  NodeMat& E(std::size_t j) { return E_[j]; }
  BorderMat& B(std::size_t j) { return B_[j]; }
  GlobalMat& C() { return C_; }
  NodeVec& g(std::size_t j) { return g_[j]; }
  GlobalVec& gG() { return gG_; }

  /// Holds unknowns at their value: node dimensions node_mask[i] == false (every node) and globals
  /// global_mask[i] == false get identity rows and a zero gradient.
  void hold(const std::array<bool, kNodeDim>& node_mask, const std::array<bool, kGlobalDim>& global_mask);

  /// Solves (H + lambda diag(H)) d = -g; false when not positive definite.
  bool solve(double lambda, std::vector<NodeVec>& dx, GlobalVec& dG);
  /// Factorises H undamped without the gradient's share of the solve (node_covariance's need); false
  /// when not positive definite.
  bool factor_undamped() { return factor(0.0, false); }
  /// After a successful solve(0, ...) or factor_undamped(): the 9 x 9 block of H^-1 of node k (its
  /// marginal covariance).
  NodeMat node_covariance(std::size_t k) const;

 private:
  // The factorisation below (lambda: as solve), and with_gradient the forward substitution of -g.
  bool factor(double lambda, bool with_gradient);
  std::vector<NodeMat> D_, E_;
  std::vector<BorderMat> B_;
  GlobalMat C_;
  std::vector<NodeVec> g_;
  GlobalVec gG_;
  // Factorisation of the last solve.
  std::vector<NodeMat> U_;     // L_j^-T (upper triangular)
  std::vector<NodeMat> Mt_;    // M_j^T
  std::vector<BorderMat> ZB_;  // L^-1 B, per node
  std::vector<NodeVec> zr_;    // L^-1 (-g), per node
  GlobalVec rG_;               // the globals' right-hand side after the nodes' elimination
  // Computed once on the identity so that it is never moved or copied with Eigen's uninitialised
  // ComputationInfo (UBSan: "not a valid value for type 'ComputationInfo'").
  Eigen::LLT<GlobalMat> S_{GlobalMat::Identity()};
};

}  // namespace armtrack::est::detail
