// The whole session folder: the four required files and the optional truth.csv.
#include <armtrack/io/session_folder.hpp>

#include <system_error>

#include "csv.hpp"

namespace armtrack::io {

SessionFolder read_session_folder(const std::filesystem::path& dir, bool with_truth) {
  if (!std::filesystem::is_directory(dir))
    throw detail::format_error(dir, 1, 1, "a session folder (directory)", "no such directory");
  SessionFolder s;
  s.imu = read_imu_csv(dir / "imu.csv");
  s.detections = read_detections_csv(dir / "detections.csv");
  s.camera = read_camera_yaml(dir / "camera.yaml");
  s.subject = read_subject_yaml(dir / "subject.yaml");
  if (with_truth && std::filesystem::exists(dir / "truth.csv")) s.truth = read_truth_csv(dir / "truth.csv");
  return s;
}

void write_session_folder(const std::filesystem::path& dir, const SessionFolder& session) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw detail::format_error(dir, 1, 1, "a directory that can be created", ec.message());
  write_imu_csv(dir / "imu.csv", session.imu);
  write_detections_csv(dir / "detections.csv", session.detections);
  write_camera_yaml(dir / "camera.yaml", session.camera);
  write_subject_yaml(dir / "subject.yaml", session.subject);
  if (!session.truth.empty()) write_truth_csv(dir / "truth.csv", session.truth);
}

}  // namespace armtrack::io
