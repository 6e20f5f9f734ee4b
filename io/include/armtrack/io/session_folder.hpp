#pragma once
// The offline session folder (interchange format, see README "Session folder"): imu.csv,
// detections.csv, camera.yaml, subject.yaml, truth.csv, states.csv. Readers throw io::FormatError
// naming file, line and column; writers throw io::FormatError when the file cannot be written.
//
// CSV rules (issue 3): the header must contain the named columns (any order; extra columns are
// ignored), rows are in strictly increasing time, every cell is a finite number, a quaternion whose
// norm is within 1 +- 0.01 is renormalised (beyond: error), empty u,v in detections.csv = occluded.
// A missing file is an error at FILE:1:1.
#include <armtrack/estimator/types.hpp>

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace armtrack::io {

/// A malformed or unreadable file. what() reads "FILE:LINE:COLUMN: expected ..., got ...".
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::vector<est::ImuMeasurement> read_imu_csv(const std::filesystem::path& file);
void write_imu_csv(const std::filesystem::path& file, const std::vector<est::ImuMeasurement>& rows);

std::vector<est::PixelDetection> read_detections_csv(const std::filesystem::path& file);
void write_detections_csv(const std::filesystem::path& file, const std::vector<est::PixelDetection>& rows);

est::CameraModel read_camera_yaml(const std::filesystem::path& file);
void write_camera_yaml(const std::filesystem::path& file, const est::CameraModel& camera);

est::Subject read_subject_yaml(const std::filesystem::path& file);
void write_subject_yaml(const std::filesystem::path& file, const est::Subject& subject);

std::vector<est::TruthSample> read_truth_csv(const std::filesystem::path& file);
void write_truth_csv(const std::filesystem::path& file, const std::vector<est::TruthSample>& rows);

/// The states.csv header: t,wx,wy,wz,ex,ey,ez,flexion_deg,elevation_deg,plane_deg,rotation_deg,mode
/// then the extras sx,sy,sz (shoulder), vx,vy,vz (wrist velocity), cov_xx..cov_zz (wrist covariance,
/// m^2, upper triangle), vision_used, outlier_rejected (0/1), constraint_residual_m. On reading, the
/// extras are optional (0 when absent).
std::string states_csv_header();
/// "fused", "occluded", "inertial", "deterministic".
std::string_view mode_name(est::Mode mode);
std::optional<est::Mode> parse_mode(std::string_view name);

std::vector<est::ArmEstimate> read_states_csv(const std::filesystem::path& file);
void write_states_csv(const std::filesystem::path& file, const std::vector<est::ArmEstimate>& rows);

/// Everything of a folder; missing optional files leave their members empty.
struct SessionFolder {
  std::vector<est::ImuMeasurement> imu;
  std::vector<est::PixelDetection> detections;
  est::CameraModel camera;
  est::Subject subject;
  std::vector<est::TruthSample> truth;  ///< empty when truth.csv is absent
};
/// Reads imu.csv, detections.csv, camera.yaml, subject.yaml (required) and truth.csv (if present and
/// with_truth; a caller that has no use for the truth spares its parsing, a third of the folder).
SessionFolder read_session_folder(const std::filesystem::path& dir, bool with_truth = true);
/// Creates DIR if needed and writes every file; truth.csv only when there is truth.
void write_session_folder(const std::filesystem::path& dir, const SessionFolder& session);

}  // namespace armtrack::io
