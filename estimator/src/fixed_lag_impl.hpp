#pragma once
// Internal: the fixed-lag smoother's state (fixed_lag.hpp). The measurements of the window's nodes
// are shared; each root in play (Hypothesis) has its own states, prior and cost.
#include <armtrack/estimator/fixed_lag.hpp>
#include <armtrack/estimator/residuals/inertial_residual.hpp>
#include <armtrack/estimator/residuals/orientation_process_residual.hpp>

#include <limits>
#include <optional>

#include "window_system.hpp"

namespace armtrack::est {

namespace detail {

inline constexpr int kPriorDim = kNodeDim + kGlobalDim;  ///< a node and the globals
using PriorVec = Eigen::Matrix<double, kPriorDim, 1>;
using PriorMat = Eigen::Matrix<double, kPriorDim, kPriorDim>;

/// One IMU sample after a node (up to and including the next node's).
struct Sample {
  double t = 0.0;
  Eigen::Quaterniond q_W_B = Eigen::Quaterniond::Identity();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  ///< measured world acceleration (eq. 6)
};

struct Pixel {
  double stamp = 0.0;  ///< the detection's time stamp, s (seen at stamp + td)
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  std::shared_ptr<const ceres::CostFunction> residual;  ///< PixelResidual on (p, v) of its node and td
};

/// The measurements of one node: its sample, the samples to the next node and their preintegration,
/// the detections seen after it, and the constant Jacobians of its linear residuals.
struct NodeData {
  Sample node;
  std::vector<Sample> after;  ///< samples in (t, t_next]; the last is the next node's when closed
  InertialIncrement increment;
  bool closed = false;
  std::vector<Pixel> pixels;
  std::shared_ptr<const ceres::CostFunction> length;  ///< LengthResidual at the node
  // Linear residuals to the next node (when closed): functors and their constant Jacobians.
  std::shared_ptr<const ceres::CostFunction> inertial, orientation;
  Eigen::Matrix<double, 6, kNodeDim> Ia, Ib;
  Eigen::Matrix<double, 6, kGlobalDim> Ig;
  Eigen::Matrix<double, 3, kNodeDim> Oa, Ob;
  // ... and their constant share of the normal equations (J^T J of both): node j (a), j + 1 (b), globals.
  NodeMat Haa, Hab, Hbb;
  BorderMat HaG, HbG;
  GlobalMat HGG;
  // ... and what they give this node's diagonal and border blocks together with the previous node's
  // (Hbb, HbG of node j - 1 plus Haa, HaG of node j; when closed and not the first): set, not summed,
  // by every linearisation.
  NodeMat D_linear;
  BorderMat B_linear;
};

/// Gaussian prior on the oldest node and the globals (the marginalised past):
///   cost(y) = c0 + g^T d + d^T H d / 2,  d = y - y_lin,  y = (x_0, bias, td).
struct Prior {
  PriorMat H = PriorMat::Zero();
  PriorVec g = PriorVec::Zero();
  PriorVec y_lin = PriorVec::Zero();
  double c0 = 0.0;
};

/// One root in play: the window's states, its prior, its cost at the last solve.
struct Hypothesis {
  std::vector<NodeVec> x;  ///< aligned with the node data (a vector: indexed in every inner loop)
  GlobalVec G = GlobalVec::Zero();
  Prior prior;
  double cost = 0.0;
  std::deque<std::optional<NodeMat>> cov;  ///< marginal covariances of the last solve
  WindowSystem system;                     ///< normal equations at the last solution
  bool factored = false;  ///< system factorised (at most slightly damped): the covariances' factor
};

}  // namespace detail

struct FixedLagSmoother::Impl {
  Impl(const CameraModel& c, const Subject& s, const EkfOptions& e, const FixedLagOptions& o);

  // Bookkeeping (fixed_lag.cpp).
  void add_sample(const ImuMeasurement& imu);
  void start(const PixelDetection& det, const detail::Sample& at);
  void close_node();
  bool attach(const PixelDetection& det, bool first_fix);
  void attach_pending();
  void step();
  void settle();
  void spawn_mirror();
  void output(double t_until);
  ArmEstimate estimate_at(const detail::Hypothesis& h, std::size_t j, const detail::Sample& s) const;
  ArmEstimate describe(std::size_t j, const detail::Sample& s);
  void restart();

  // The window's problem (fixed_lag_solve.cpp).
  double cost(const detail::Hypothesis& h, const std::vector<detail::NodeVec>& x,
              const detail::GlobalVec& G) const;
  double linearize(detail::Hypothesis& h) const;
  void solve(detail::Hypothesis& h, int max_iterations);
  double minimise(detail::Hypothesis& h, int max_iterations);
  const detail::NodeMat& node_covariance(detail::Hypothesis& h, std::size_t j);
  void marginalise(detail::Hypothesis& h) const;
  void close_linear_residuals(detail::NodeData& d, double dt_next) const;
  std::array<bool, detail::kNodeDim> node_mask() const;
  std::array<bool, detail::kGlobalDim> global_mask() const;
  detail::Prior initial_prior(const detail::NodeVec& x0, const detail::GlobalVec& G) const;
  void release_time_offset(detail::Hypothesis& h) const;

  CameraModel camera;
  Subject subject;
  EkfOptions ekf;
  FixedLagOptions o;
  double q = 0.0;                                     ///< white acceleration density, (m/s^2)^2 s
  Eigen::Vector3d sigma_e = Eigen::Vector3d::Zero();  ///< stationary std of eps
  std::deque<detail::NodeData> data;
  std::vector<detail::Hypothesis> hyps;  ///< [0] is the one followed
  std::optional<detail::Sample> last;    ///< the newest IMU sample
  std::vector<PixelDetection> pending;   ///< detections newer than the samples, or before a first fix
  std::vector<ArmEstimate> ready;
  double t_out = -std::numeric_limits<double>::infinity();      ///< the newest state given out
  double t_start = 0.0;                                         ///< the first node's time
  double t_passage = -std::numeric_limits<double>::infinity();  ///< the last passage a root was tried at
  double t_question = 0.0;  ///< the passage (or first fix) of the two roots in play
  double t_tried = -std::numeric_limits<double>::infinity();  ///< the passage of the last try
  double tried_separation = 0.0;                              ///< the roots' separation at that try, m
  bool td_released = false;
  bool has_out = false;                                  ///< a state was given out since the start
  Eigen::Vector3d last_out_W = Eigen::Vector3d::Zero();  ///< the wrist given out last
  Eigen::Vector3d handover_W = Eigen::Vector3d::Zero();  ///< added to the followed root's states
  double length_weight = 1.0;  ///< graduated non-convexity: the length residual's weight in a first pass
  int rejections = 0;
  FixedLagStats stats;
  // minimise()'s scratch, kept to spare an allocation per iteration.
  std::vector<detail::NodeVec> dx_scratch;
  std::vector<detail::NodeVec> x_scratch;
};

}  // namespace armtrack::est
