#pragma once
// Fixed-lag smoother (beyond the paper; `armtrack fuse --lag`, the fusion node's lagged track): the
// state at t - L of every IMU sample t, from a sliding-window MAP estimate over the last window_s of data.
//
// Why: where the camera ray grazes the upper-arm sphere the causal filter must bet on one of the
// length constraint's two roots, and #3 measured that about 0.4 s of later data settle which one is
// the arm. A clinician watching from the hospital does not need the arm 10 ms after the movement
// (the link alone adds 50-200 ms), but needs it right and without jumps.
//
// The problem is the batch smoother's (map_smoother.hpp), with the same residual functors
// (residuals/*.hpp): inertial (eq. 4-6, bias, the orientation error's gravity leak), orientation error
// Gauss-Markov, upper-arm length (eq. 24), reprojection at exposure time + td (eq. 25), priors.
//
// Choices, and why (cost first: a 10-minute session has 60,000 IMU samples and must take < 3 s, a live
// patient at most 15 % of a core, every sample's cost p99 <= 2 ms):
// - Nodes every node_stride IMU samples (4: 25 Hz, the camera's rate), not one per sample: the
//   inertial residual between two nodes is the preintegrated acceleration of their samples
//   (InertialIncrement), the length residual sits at each node, a detection on the node before its
//   exposure. Between nodes each sample's state is the node's propagated through that sample's
//   measured acceleration (the mean of the inertial model; its 40 ms of noise is 0.2 mm).
// - A solve on every new node (25 Hz): a few Levenberg-Marquardt iterations started from the last
//   solution, on normal equations of O(n) block-tridiagonal structure solved by hand
//   (window_system.hpp). Ceres rebuilds its program and its sparse factorisation on every Solve; for
//   this problem size that set-up alone is most of a millisecond, 15,000 times a session.
//   The inertial and orientation residuals are linear: their Jacobians are evaluated once per node.
// - Marginalisation: a node leaving the window (older than window_s behind the newest) is removed by
//   the Schur complement of the residuals that touch it, linearised at the current estimate (as in
//   OKVIS and VINS-Mono); the result is a Gaussian prior on the next node and the globals (bias, td),
//   with the bias' Gauss-Markov and td's random-walk process noise added for the time it spans.
// - The root question is settled inside the window. A passage is where the two roots of the length
//   constraint come within tangent_m of each other (their half separation h, set by the wrist's ray
//   and the forearm, at a local minimum below it): the roots can swap only there. Once they are
//   spawn_separation_m apart again, the window is copied with every node after the passage moved to the
//   other root (the mirror of the elbow's along-ray offset c, or the other root where the estimate lies
//   between them), and both copies are solved on every node. The one whose total cost (window + prior
//   + what was marginalised: pixels, length, inertial and orientation terms after the passage) is lower
//   by decision_margin wins (after max_undecided_s, the lower one). While undecided the output follows
//   the lower-cost copy (with follow_margin of hysteresis); a new passage while one is open settles the
//   open one as the likelier and opens its own (a hypothesis is a root choice per passage, at most two
//   in play). Undecided states are flagged ambiguous, each with the two copies' mixture covariance
//   (weights exp(-cost)) about it, which spans both roots. At the start the first fix's two roots are
//   the two copies.
// - The track given out never jumps: when the followed copy changes (or a re-solve moves the state
//   given out last), the difference to what was shown fades in with handover_tau_s, at most
//   max_handover_step_m per state, and is added to the states' covariance while it lasts.
#include <armtrack/estimator/ekf.hpp>
#include <armtrack/estimator/residuals/inertial_residual.hpp>
#include <armtrack/estimator/types.hpp>

#include <deque>
#include <memory>
#include <vector>

namespace armtrack::est {

struct FixedLagOptions {
  double lag_s = 0.5;      ///< L: a sample's state is given once data up to t + L are in, s (0: at once)
  double window_s = 1.25;  ///< data kept in the window behind the newest node, s (at least L + 2 nodes)
  int node_stride = 4;     ///< IMU samples per node (4 at 100 Hz: 25 Hz)
  /// Levenberg-Marquardt iterations per solve. Each node is solved again on every node while in the
  /// window (~30 times), so a solve need not converge: 3 measured as accurate as 4 (bench-estimator
  /// --lag-only, 15 sessions: mean RMSE 2.30 against 2.59 cm) at 3/4 of the cost.
  int max_iterations = 3;
  double constraint_sigma_m = 0.006;  ///< std of the upper-arm length residual at each node, m
  /// A first pass of each solve with the length std this much larger (graduated non-convexity; 1: none).
  /// Off: from the previous solution it moved nothing but the cost (the same 15 sessions with 3.0: the
  /// same states at 4 iterations, and 1/3 of the time).
  double gnc_sigma_factor = 1.0;
  int gnc_iterations = 2;          ///< its iterations
  bool orientation_error = true;   ///< estimate the orientation error eps at every node (ekf.hpp)
  double orientation_tau_s = 0.0;  ///< its correlation time in the window, s (0: the tracker's)
  double gate_px = 30.0;      ///< detections further than this from the window's estimate are dropped, px
  double robust_scale = 2.5;  ///< Huber scale of the whitened reprojection residual
  double tangent_m = 0.04;    ///< a passage: the roots' half separation h below this, m
  /// The other root is tried once the roots are this far apart again, m (0.12 measured the same
  /// accuracy and tries it 0.1-0.3 s later on slow passages).
  double spawn_separation_m = 0.08;
  double decision_margin = 3.0;  ///< cost (half chi-square) by which a root must win to end the question
  double follow_margin = 0.5;    ///< while undecided, the output follows the other root once it leads by this
  double passage_gap_s = 0.2;    ///< a passage this long after the open question's is a new one, s
  double handover_tau_s = 0.1;   ///< a change of the followed state fades in with this time constant, s
  double max_handover_step_m = 0.015;  ///< ... by at most this much per state, m
  double merge_distance_m = 0.02;      ///< two copies closer than this everywhere are one, m
  double max_undecided_s = 3.0;  ///< the question is closed (likelier kept) this long after the passage, s
  int reinit_after_rejections = 15;  ///< consecutive gated-out detections that restart the smoother
  /// td is held at 0 this long after the first fix, s: while the velocity is still unknown, proj(p + v td)
  /// is bilinear in v and td (the tracker's TrackerOptions::time_offset_delay_s).
  double time_offset_delay_s = 2.0;
  double inertial_after_s = 0.25;  ///< without a detection within this long a state is kInertial, s
};

/// Counters for diagnostics.
struct FixedLagStats {
  long solves = 0;
  long iterations = 0;
  long spawned = 0;         ///< second roots tried
  long switched = 0;        ///< decisions for the second root
  long followed_other = 0;  ///< undecided questions where the output moved to the other root
  long rejected = 0;        ///< detections gated out
  long restarts = 0;
  long marginalised = 0;  ///< nodes moved into the prior
};

class FixedLagSmoother {
 public:
  /// ekf: the noise model (the tracker's, with its orientation-error correlation time).
  FixedLagSmoother(const CameraModel& camera, const Subject& subject, const EkfOptions& ekf,
                   FixedLagOptions options = {});
  ~FixedLagSmoother();
  FixedLagSmoother(FixedLagSmoother&&) noexcept;
  FixedLagSmoother& operator=(FixedLagSmoother&&) noexcept;

  /// One IMU sample (orientation already filtered as the tracker's), times strictly increasing.
  void feed_imu(const ImuMeasurement& imu);
  /// One detection (any order, as long as its time is inside the window).
  void feed_detection(const PixelDetection& detection);
  /// End of the data: solves once more and gives every remaining sample (with less than L behind it).
  void finish();
  /// The estimates that became ready since the last call, oldest first: each IMU sample's once, from
  /// the smoother's first fix on (none while it has none).
  std::vector<ArmEstimate> take();

  const FixedLagOptions& options() const { return options_; }
  FixedLagStats stats() const;
  /// The time offset of the followed root, s (detections were seen at stamp + offset).
  double time_offset_s() const;

  /// For tests: the followed root's window as per-sample estimates (every sample of every node), and
  /// the number of roots in play.
  std::vector<ArmEstimate> window_estimates() const;
  int hypotheses() const;

 private:
  struct Impl;
  FixedLagOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::est
