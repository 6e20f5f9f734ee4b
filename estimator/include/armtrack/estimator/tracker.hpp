#pragma once
// The estimator's one entry point (facade): feed_imu() / feed_detection() in ARRIVAL order, an
// ArmEstimate per IMU sample. No files, no threads, no clocks: the live fusion node and the offline
// `armtrack fuse` drive the same object.
//
// Asynchrony: every IMU sample predicts the filter to its own time, every detection corrects it at
// its own exposure time. A detection that arrives after newer IMU samples (camera latency) rewinds
// the filter to the last snapshot before its time and re-propagates the buffered inputs (out-of-
// sequence measurement), so the result equals in-order processing; history_s bounds how far back.
#include <armtrack/estimator/deterministic.hpp>
#include <armtrack/estimator/ekf.hpp>
#include <armtrack/estimator/fixed_lag.hpp>
#include <armtrack/estimator/lm_refiner.hpp>
#include <armtrack/estimator/orientation_filter.hpp>
#include <armtrack/estimator/types.hpp>

#include <deque>
#include <optional>
#include <vector>

namespace armtrack::est {

struct TrackerOptions {
  Method method = Method::kEkfLm;      ///< fusion method (kDeterministic needs an upper-arm IMU)
  EkfOptions ekf;                      ///< filter noise model and states
  LmOptions lm;                        ///< accuracy improvement model (kEkfLm)
  DeterministicOptions deterministic;  ///< sphere-ray method (kDeterministic)
  double history_s = 2.0;              ///< how late a detection may arrive and still be fused, s (0: none)
  int max_synthetic_frames = 5;        ///< empty frames bridged by eq. (20-22) synthetic pixels (0: none)
  double synthetic_sigma_px = 8.0;     ///< std of a synthetic pixel, px, times the frames bridged so far
  double inertial_after_s = 0.25;      ///< without a fused pixel for this long the mode is kInertial, s
  double init_window_s = 1.0;          ///< both roots of the first fix are filtered at least this long, s
  double init_max_window_s = 10.0;     ///< ... and at most this long, s
  double init_decision_margin = 20.0;  ///< cost (summed NIS) by which the kept root must win
  /// kEkfLm: roots closer than this (near-tangent ray) spawn the other root, m (0: never).
  /// Measured over 3 seeds x 3 patterns x {plain, occlusions, offset}: mean wrist RMSE at 0.08 m circle
  /// 8.5, rectangle 4.9, reach 4.3 cm; at 0.05 m 8.0, 4.1, 4.0 cm.
  double mirror_spawn_m = 0.05;
  /// Report the mixture of a decided track and its undecided mirror root (false: the likelier). Under
  /// the noise it lowers the causal wrist RMSE in 25 of 27 sim sessions (3 seeds x 3 patterns x
  /// plain / occlusions / offset; means circle 8.0 -> 6.7, rectangle 4.1 -> 3.6, reach 4.0 -> 3.7 cm),
  /// but on exact data the two roots stay equally likely for seconds near the tangent and the mixture
  /// is centimetres off the (continuous, right) track: off by default, noise-free sessions must come
  /// out to millimetres. A live deployment may prefer it on.
  bool blend_hypotheses = false;
  double merge_distance_m = 0.02;        ///< two hypotheses closer than this are one, m
  int reinit_after_rejections = 15;      ///< consecutive gated-out pixels that restart the filter
  bool constrain_without_vision = true;  ///< kEkfLm: upper-arm length update on frames with no pixel
  /// kEkfLm: estimate the time offset in a companion pixel-only EKF and hand it to the hypotheses,
  /// which hold it. In the constrained filter the offset absorbs the length constraint's near-tangent
  /// inconsistencies (v td shifts the wrist sideways for free): it drifted to +100 ms on a session
  /// without offset. Only pixels and the inertial prediction inform the companion.
  bool separate_time_offset = true;
  double time_offset_delay_s = 2.0;  ///< the companion holds td this long after the first fix, s
  bool record_for_smoother = false;  ///< keep every prediction/correction for the smoother (sets history_s 0)
  /// Gyro-aided orientation (orientation_filter.hpp) applied to every IMU sample before the filter.
  OrientationFilterOptions orientation;
  /// Also run the fixed-lag smoother (fixed_lag.hpp) on the same inputs (not for kDeterministic):
  /// take_lagged() gives its states, each L = fixed_lag.lag_s behind the data.
  bool lagged = false;
  FixedLagOptions fixed_lag;  ///< its settings
  /// The causal filter itself: false runs only the lagged track (`armtrack fuse --lag`, where the
  /// causal states are not written): feed_imu() then gives no estimate, and stats() count only the
  /// samples fed.
  bool causal = true;
};

/// One node of the filter's history for the fixed-interval smoother: the prediction to time t and
/// the posterior after the corrections at t.
struct FilterNode {
  double t = 0.0;
  int imu_index = -1;  ///< index of the IMU sample this node ends (-1: a detection time)
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();  ///< specific force of the prediction into this node
  StateVector x_pred, x_post;
  StateMatrix P_pred, P_post;
};

/// Counters for diagnostics (printed by tools).
struct TrackerStats {
  long imu_samples = 0;
  long detections = 0;
  long fused = 0;      ///< real pixels fused
  long rejected = 0;   ///< pixels gated out, eq. (23)
  long synthetic = 0;  ///< synthetic pixels fused, eq. (20-22)
  long late = 0;       ///< detections that arrived after newer IMU samples (re-propagated)
  long too_late = 0;   ///< detections older than the history (dropped)
  long reinitialisations = 0;
};

class Tracker {
 public:
  Tracker(const CameraModel& camera, const Subject& subject, TrackerOptions options = {});

  /// Feeds one IMU sample (times strictly increasing; others are ignored and return nullopt).
  /// Returns the estimate at its time, or nullopt before the first usable detection.
  std::optional<ArmEstimate> feed_imu(const ImuMeasurement& imu);

  /// Feeds one detection (any time order within history_s). Returns false when it was dropped.
  bool feed_detection(const PixelDetection& detection);

  /// Estimates of the IMU samples still in the history, revised by late detections, oldest first.
  const std::deque<ArmEstimate>& recent_estimates() const { return recent_; }

  /// Current camera-IMU time offset estimate, s (detections were seen at stamp + offset).
  double time_offset_s() const;

  /// The lagged track (options.lagged): the states that became ready since the last call, oldest first.
  std::vector<ArmEstimate> take_lagged();
  /// End of the data: the lagged track's remaining states become ready (with less than L behind them).
  void finish_lagged();
  /// The fixed-lag smoother, or nullptr without options.lagged.
  const FixedLagSmoother* lagged() const { return lagged_ ? &*lagged_ : nullptr; }
  TrackerStats stats() const;
  /// The filter history (options.record_for_smoother), one segment per (re)initialisation.
  std::vector<std::vector<FilterNode>> filter_segments() const;
  const TrackerOptions& options() const { return options_; }

  struct Hypothesis {  // one root of the first fix, filtered until the init window decides
    WristEkf ekf;
    double cost = 0.0;  ///< accumulated NIS of its pixels and constraint
    std::vector<FilterNode> nodes;
    long parent_nodes = -1;  ///< a mirror root: how many nodes its parent had when it was spawned
  };
  struct Core {  // everything a late detection must rewind: copied at every IMU sample
    std::vector<Hypothesis> hyps;
    int best = 0;
    bool decided = false;
    double t_init = 0.0;
    double t_split = 0.0;  ///< when the current pair of hypotheses came to be
    std::optional<ImuMeasurement> last_imu;
    std::optional<WristEkf>
        td_ekf;  ///< companion pixel-only filter of the time offset (separate_time_offset)
    int imu_count = 0;
    std::optional<PixelDetection> z1, z2;  ///< the last two real pixels fused (eq. 20-21)
    int misses = 0, rejections = 0;
    double t_last_fused = -1e300, t_last_slot = -1e300;
    Mode mode = Mode::kFused;
    bool vision_used = false, outlier_rejected = false;
    DeterministicSolver deterministic;
    TrackerStats counts;  ///< fused / rejected / synthetic / reinitialisations (rewound with the core)
    std::vector<std::vector<FilterNode>> closed_segments;  ///< smoother history before a restart
  };

 private:
  std::optional<ArmEstimate> process_imu(Core& core, const ImuMeasurement& imu);
  void process_detection(Core& core, const PixelDetection& det);
  void initialize(Core& core, const PixelDetection& det, const Eigen::Quaterniond& q_W_B);
  void fuse_pixel(Core& core, Hypothesis& h, const Eigen::Vector2d& uv, const Eigen::Quaterniond& q_W_B);
  void bridge_gap(Core& core, const PixelDetection& det, const Eigen::Quaterniond& q_W_B);
  void decide(Core& core, double t);
  void spawn_mirror(Core& core, const Eigen::Vector2d& uv, const Eigen::Quaterniond& q_W_B);
  ArmEstimate make_estimate(const Core& core, const ImuMeasurement& imu) const;
  std::optional<ArmEstimate> deterministic_estimate(const Core& core, const ImuMeasurement& imu) const;
  void replay_from(std::size_t snapshot_index);
  bool separate_td() const;
  void update_time_offset(Core& core, const PixelDetection& det);
  void trim_history();

  CameraModel camera_;
  Subject subject_;
  TrackerOptions options_;
  TrackerStats stats_;
  Core core_;
  OrientationFilter orientation_filter_;    ///< not rewound: every IMU sample passes it once, in order
  std::optional<FixedLagSmoother> lagged_;  ///< not rewound either: it takes detections in any order
  struct Snapshot {
    double t;
    Core core;
  };
  std::deque<Snapshot> snapshots_;         ///< core after each IMU sample within history_s
  std::deque<ImuMeasurement> imu_buffer_;  ///< the IMU samples of those snapshots
  std::deque<PixelDetection> det_buffer_;  ///< detections within history_s, time order
  std::deque<ArmEstimate> recent_;         ///< estimates of the buffered IMU samples
};

/// Orientation at time t >= imu.t, extrapolated with the sample's angular rate (body frame).
Eigen::Quaterniond orientation_at(const ImuMeasurement& imu, double t);

}  // namespace armtrack::est
