#pragma once
// Plain input/output structs of the estimator: SI units, double seconds, frames in names.
// No middleware, no files: nodes and tools convert to and from these.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

namespace armtrack::est {

/// One inertial sample (interchange imu.csv row).
struct ImuMeasurement {
  double t = 0.0;                                             ///< measurement time, s
  Eigen::Quaterniond q_W_B = Eigen::Quaterniond::Identity();  ///< rotates sensor vectors into W
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();              ///< specific force, m/s^2, sensor frame
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();          ///< angular rate, rad/s, sensor frame
  std::optional<Eigen::Vector3d> m_B;                         ///< magnetic field (device units), if any
};

/// One camera frame's wrist-band centroid (interchange detections.csv row).
struct PixelDetection {
  double t = 0.0;                        ///< exposure time, s, same clock as the IMU
  std::optional<Eigen::Vector2d> uv_px;  ///< raw (distorted) pixel; empty = no detection (occluded)
};

/// Pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3) and its world pose.
struct CameraModel {
  int image_width = 640;
  int image_height = 480;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();                         ///< intrinsics, px
  Eigen::Matrix<double, 5, 1> dist = Eigen::Matrix<double, 5, 1>::Zero();  ///< k1 k2 p1 p2 k3
  Eigen::Matrix3d R_cw = Eigen::Matrix3d::Identity();                      ///< P_C = R_cw * P_W + t_cw
  Eigen::Vector3d t_cw = Eigen::Vector3d::Zero();                          ///< m
};

enum class ImuSegment { kForearm, kUpperArm };
enum class Side { kRight, kLeft };

/// The arm model of paper section 3.1: fixed shoulder, known segment lengths.
struct Subject {
  double upper_arm_length = 0.30;                          ///< L1, m
  double forearm_length = 0.25;                            ///< L2, m
  Eigen::Vector3d p_shoulder_W = Eigen::Vector3d::Zero();  ///< m
  ImuSegment imu_segment = ImuSegment::kForearm;
  Side side = Side::kRight;
  Eigen::Vector3d forward_W = Eigen::Vector3d::UnitY();  ///< facing direction (unit, horizontal)
};

/// Ground truth of a simulated or optically measured session (truth.csv row).
struct TruthSample {
  double t = 0.0;
  Eigen::Vector3d p_shoulder_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_elbow_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_wrist_W = Eigen::Vector3d::Zero();
};

enum class Mode { kFused, kOccluded, kInertial, kDeterministic };
enum class Method { kDeterministic, kInertial, kEkf, kEkfLm };

/// Joint angles, degrees (ISB shoulder recommendation, Wu et al. 2005).
struct JointAngles {
  double elbow_flexion_deg = 0.0;       ///< 0 = straight
  double shoulder_elevation_deg = 0.0;  ///< humerus elevation from hanging down
  double shoulder_plane_deg = 0.0;      ///< plane of elevation, 0 = abduction, 90 = forward flexion
  double shoulder_rotation_deg = 0.0;   ///< axial rotation
};

/// The estimate at one IMU sample (states.csv row).
struct ArmEstimate {
  double t = 0.0;
  Eigen::Vector3d p_wrist_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_elbow_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_shoulder_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_wrist_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_wrist_W = Eigen::Matrix3d::Zero();  ///< m^2
  Eigen::Matrix3d cov_elbow_W = Eigen::Matrix3d::Zero();  ///< m^2
  JointAngles angles;
  Mode mode = Mode::kFused;
  /// The camera ray meets the upper-arm sphere twice and the data do not yet tell which root is the
  /// arm: the covariances span both roots (show "uncertain", not this pose).
  bool ambiguous = false;
  bool vision_used = false;       ///< a detection was fused since the previous sample
  bool outlier_rejected = false;  ///< the last detection was gated out
  double constraint_residual_m = 0.0;
};

}  // namespace armtrack::est
