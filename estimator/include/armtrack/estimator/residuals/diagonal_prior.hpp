#pragma once
// Independent Gaussian prior on one parameter block: r = (x - x0) / sigma (per element), dr/dx =
// diag(1 / sigma). The smoothers' priors on the bias, the time offset and the first orientation error.
#include <ceres/ceres.h>
#include <Eigen/Core>

namespace armtrack::est {

class DiagonalPrior : public ceres::CostFunction {
 public:
  DiagonalPrior(const Eigen::VectorXd& x0, const Eigen::VectorXd& sigma)
      : x0_(x0), inv_(sigma.cwiseInverse()) {
    set_num_residuals(static_cast<int>(x0.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(x0.size()));
  }
  static ceres::CostFunction* Create(const Eigen::VectorXd& x0, const Eigen::VectorXd& sigma) {
    return new DiagonalPrior(x0, sigma);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const long n = x0_.size();
    for (long i = 0; i < n; ++i) residuals[i] = (x[0][i] - x0_[i]) * inv_[i];
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[0], n,
                                                                                           n);
      J = inv_.asDiagonal();
    }
    return true;
  }

 private:
  Eigen::VectorXd x0_, inv_;
};

}  // namespace armtrack::est
