// Every malformed input is an io::FormatError whose message starts "FILE:LINE:COLUMN: expected".
#include <gtest/gtest.h>
#include <armtrack/io/session_folder.hpp>

#include <functional>

#include "test_dir.hpp"

namespace armtrack::io {
namespace {

using testing::TempDir;

const std::string kImuHeader = "t,qw,qx,qy,qz,ax,ay,az,gx,gy,gz\n";
const std::string kImuRow = "0,1,0,0,0,0,0,9.81,0,0,0\n";

// Runs READ and checks the error names FILE:LINE:COLUMN and contains WHAT.
void expect_format_error(const std::function<void()>& read, const std::filesystem::path& file, int line,
                         int column, const std::string& what) {
  try {
    read();
    ADD_FAILURE() << "no error for " << file;
  } catch (const FormatError& e) {
    const std::string msg = e.what();
    const std::string where =
        file.string() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": expected";
    EXPECT_EQ(msg.rfind(where, 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_NE(msg.find(", got "), std::string::npos) << msg;
  }
}

TEST(MalformedFiles, missing_column_names_the_column_at_the_header) {
  TempDir dir;
  const auto p = dir.write("imu.csv", "t,qw,qx,qy,qz,ax,ay,gx,gy,gz\n0,1,0,0,0,0,0,0,0,0\n");
  expect_format_error([&] { read_imu_csv(p); }, p, 1, 29, "'az'");
}

TEST(MalformedFiles, non_numeric_cell_names_its_line_and_column) {
  TempDir dir;
  const auto p = dir.write("imu.csv", kImuHeader + kImuRow + "0.01,1,0,0,0,0,abc,9.81,0,0,0\n");
  expect_format_error([&] { read_imu_csv(p); }, p, 3, 16, "'abc'");
}

TEST(MalformedFiles, non_finite_number_is_rejected) {
  TempDir dir;
  const auto p = dir.write("truth.csv", "t,sx,sy,sz,ex,ey,ez,wx,wy,wz\n0,0,0,0,0,0,0,nan,0,0\n");
  expect_format_error([&] { read_truth_csv(p); }, p, 2, 15, "finite number");
}

TEST(MalformedFiles, time_going_backwards_is_rejected) {
  TempDir dir;
  const auto p = dir.write("detections.csv", "t,u,v\n0.00,1,2\n0.04,,\n0.04,3,4\n");
  expect_format_error([&] { read_detections_csv(p); }, p, 4, 1, "time order");
}

TEST(MalformedFiles, non_unit_quaternion_is_rejected) {
  TempDir dir;
  const auto p = dir.write("imu.csv", kImuHeader + kImuRow + "0.01,0.9,0,0,0,0,0,9.81,0,0,0\n");
  expect_format_error([&] { read_imu_csv(p); }, p, 3, 6, "unit quaternion");
}

TEST(MalformedFiles, short_row_names_the_missing_cell) {
  TempDir dir;
  const auto p = dir.write("imu.csv", kImuHeader + "0,1,0,0,0,0,0,9.81\n");
  expect_format_error([&] { read_imu_csv(p); }, p, 2, 19, "'gx'");
}

TEST(MalformedFiles, half_empty_detection_is_rejected) {
  TempDir dir;
  const auto p = dir.write("detections.csv", "t,u,v\n0.00,1,\n");
  expect_format_error([&] { read_detections_csv(p); }, p, 2, 8, "both");
}

TEST(MalformedFiles, unknown_mode_in_states_is_rejected) {
  TempDir dir;
  const auto p = dir.write("states.csv",
                           "t,wx,wy,wz,ex,ey,ez,flexion_deg,elevation_deg,plane_deg,rotation_deg,mode\n"
                           "0,0,0,0,0,0,0,0,0,0,0,flying\n");
  expect_format_error([&] { read_states_csv(p); }, p, 2, 23, "inertial");
}

TEST(MalformedFiles, missing_file_is_an_error_naming_the_file) {
  TempDir dir;
  const auto p = dir.path() / "nope.csv";
  expect_format_error([&] { read_imu_csv(p); }, p, 1, 1, "No such file");
  expect_format_error([&] { read_camera_yaml(p); }, p, 1, 1, "No such file");
  expect_format_error([&] { read_session_folder(dir.path()); }, dir.path() / "imu.csv", 1, 1, "existing");
}

TEST(MalformedFiles, empty_file_has_no_header) {
  TempDir dir;
  const auto p = dir.write("imu.csv", "");
  expect_format_error([&] { read_imu_csv(p); }, p, 1, 1, "header");
}

const std::string kSubjectHead = "%YAML:1.0\n---\nupper_arm_length: 0.3\nforearm_length: 0.25\n";

TEST(MalformedFiles, unknown_imu_segment_names_the_key_line) {
  TempDir dir;
  const auto p = dir.write("subject.yaml", kSubjectHead + "shoulder: [0, 0, 1.3]\nimu_segment: wrist\n");
  expect_format_error([&] { read_subject_yaml(p); }, p, 6, 1, "'wrist'");
}

TEST(MalformedFiles, missing_subject_key_is_reported) {
  TempDir dir;
  const auto p = dir.write("subject.yaml", kSubjectHead + "imu_segment: forearm\n");
  expect_format_error([&] { read_subject_yaml(p); }, p, 6, 1, "'shoulder'");
}

TEST(MalformedFiles, wrong_matrix_shape_in_camera_is_reported) {
  TempDir dir;
  const auto p =
      dir.write("camera.yaml",
                "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                "camera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1]\n"
                "distortion_coefficients: [0, 0, 0, 0, 0]\nR_cw: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                "t_cw: [0, 0, 2]\n");
  expect_format_error([&] { read_camera_yaml(p); }, p, 5, 1, "3x3");
}

TEST(MalformedFiles, non_rotation_R_cw_is_reported) {
  TempDir dir;
  const auto p = dir.write("camera.yaml",
                           "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                           "camera_matrix: [600, 0, 320, 0, 600, 240, 0, 0, 1]\n"
                           "distortion_coefficients: [0, 0, 0, 0, 0]\nR_cw: [1, 0, 0, 0, 2, 0, 0, 0, 1]\n"
                           "t_cw: [0, 0, 2]\n");
  expect_format_error([&] { read_camera_yaml(p); }, p, 7, 1, "rotation");
}

TEST(MalformedFiles, unparsable_yaml_is_an_error_not_a_crash) {
  TempDir dir;
  const auto p = dir.write("camera.yaml", "%YAML:1.0\n---\nimage_width: [640\nimage_height: 480\n");
  try {
    read_camera_yaml(p);
    ADD_FAILURE() << "no error";
  } catch (const FormatError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(p.string() + ":", 0), 0u) << e.what();
  }
}

// OpenCV 4.6 loops for ever on these (found by the fuzz targets): one document only, checked first.
TEST(MalformedFiles, second_yaml_document_is_refused_naming_its_line) {
  TempDir dir;
  const auto after_end = dir.write("subject.yaml", kSubjectHead + "...\n- x\n");
  expect_format_error([&] { read_subject_yaml(after_end); }, after_end, 6, 1, "after the document's end");
  const auto on_dashes = dir.write("camera.yaml", "%YAML:1.0\n---image_width: 640\n- x\n");
  expect_format_error([&] { read_camera_yaml(on_dashes); }, on_dashes, 2, 1, "after '---'");
  const auto again = dir.write("subject.yaml", kSubjectHead + "---\nside: left\n");
  expect_format_error([&] { read_subject_yaml(again); }, again, 5, 1, "second document");
  const auto nul = dir.write("subject.yaml", kSubjectHead + std::string("side: l\0eft\n", 13));
  expect_format_error([&] { read_subject_yaml(nul); }, nul, 5, 1, "NUL");
}

// In memory mode OpenCV puts the text itself in its message, where "(0): " may stand.
TEST(MalformedFiles, opencv_error_keeps_its_own_line_not_one_from_the_text) {
  TempDir dir;
  const auto p = dir.write("camera.yaml", std::string("%YAML:1((((00): 66666\0 .ols", 28));
  expect_format_error([&] { read_camera_yaml(p); }, p, 1, 1, "NUL");
  const auto q = dir.write("camera.yaml", "%YAML:2((((00): 0\n");
  expect_format_error([&] { read_camera_yaml(q); }, q, 1, 1, "Unsupported YAML version");
}

}  // namespace
}  // namespace armtrack::io
