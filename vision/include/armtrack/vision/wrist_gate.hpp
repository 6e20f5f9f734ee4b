#pragma once
// The fusion's prediction as a gate for the tracker (issue 17, the data-centric loop the paper's EKF
// implies: the prediction guides the measurement). The fusion's wrist estimate (an ArmState, or a
// states.csv row) is carried to the frame's exposure time at its velocity, projected into the raw
// image with its covariance (first order, through eq. (7)'s Jacobian), and the tracker's whole-frame
// reacquisition takes only a candidate inside that ellipse.
#include <armtrack/estimator/types.hpp>

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace armtrack::vision {

/// The fusion's estimate of the wrist at one time.
struct WristPrior {
  double t_s = 0.0;                                       ///< time of the estimate, s (the frames' clock)
  Eigen::Vector3d p_wrist_W = Eigen::Vector3d::Zero();    ///< m
  Eigen::Vector3d v_wrist_W = Eigen::Vector3d::Zero();    ///< m/s
  Eigen::Matrix3d cov_wrist_W = Eigen::Matrix3d::Zero();  ///< m^2
  bool ambiguous = false;  ///< ARM_AMBIGUOUS: the estimate may follow the other root of the arm
};

/// The prior of an estimator state (the ArmState conversion is live::to_est).
WristPrior wrist_prior(const est::ArmEstimate& e);

struct WristGateOptions {
  double chi2 = 13.8;         ///< Mahalanobis distance^2 bound (2 degrees of freedom, 99.9 %)
  double min_sigma_m = 0.01;  ///< floor on the position's sigma per axis, m (a filter can be overconfident)
  double accel_m_s2 = 10.0;   ///< the wrist's acceleration between estimate and frame: sigma a dt^2 / 2
  double velocity_sigma_m_s = 0.2;  ///< the velocity's sigma (not in ArmState): sigma dt, m/s
  double pixel_sigma_px = 3.0;      ///< the band centre's own noise, px
  double max_age_s = 0.5;           ///< an estimate farther than this from the frame's time makes no gate, s
  double ambiguous_scale = 3.0;     ///< ARM_AMBIGUOUS: the sigma this many times wider, and the gate may
                                    ///< reject a candidate but not pick one to start from
};

/// Where the prediction puts the band in one frame: an ellipse in the raw image.
struct ImageGate {
  cv::Point2d centre_px;                     ///< the predicted wrist, raw image
  cv::Matx22d cov_px2 = cv::Matx22d::eye();  ///< px^2
  double chi2 = 13.8;                        ///< the bound on mahalanobis2()
  bool trusted = true;                       ///< false (ARM_AMBIGUOUS): rejects, never picks

  double mahalanobis2(const cv::Point2d& p_px) const;
  bool contains(const cv::Point2d& p_px) const { return mahalanobis2(p_px) <= chi2; }
  /// The gate's boundary (full axes), for the preview and the messages.
  cv::RotatedRect ellipse() const;
};

/// The gate of a frame exposed at t_frame_s from `prior`; nullopt when the prior is too far in time
/// or the predicted wrist is not in front of the camera.
std::optional<ImageGate> project_gate(const est::CameraModel& camera, const WristPrior& prior,
                                      double t_frame_s, const WristGateOptions& options = {});

/// The prior to predict a frame at t_s from, in `priors` (time order): the last one at or before t_s,
/// else the first after it; nullptr when that one is more than max_age_s away.
const WristPrior* prior_for(const std::vector<WristPrior>& priors, double t_s, double max_age_s);

/// How fast the band can move in the image, px/s: `speed_m_s` (a wrist: 3 m/s) at the nearest the
/// wrist can come to the camera (the shoulder's depth minus the arm's length, at least 0.3 m).
double max_wrist_speed_px_s(const est::CameraModel& camera, const est::Subject& subject,
                            double speed_m_s = 3.0);

}  // namespace armtrack::vision
