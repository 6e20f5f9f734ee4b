// Fuzz target: camera.yaml (io::read_camera_yaml, OpenCV FileStorage underneath), with
// write_camera_yaml round trip (R_cw within 1e-14: the reader projects it onto the nearest rotation (an SVD,
// idempotent to a few ulp), again on the second read).
#include "io_roundtrip.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::io_roundtrip(
      data, size, "camera.yaml", [](const auto& p) { return io::read_camera_yaml(p); },
      [](const auto& p, const auto& c) { io::write_camera_yaml(p, c); },
      [](const est::CameraModel& a, const est::CameraModel& b) {
        using fuzz::same_matrix;
        fuzz::require(a.image_width == b.image_width && a.image_height == b.image_height &&
                          same_matrix(a.K, b.K) && same_matrix(a.dist, b.dist) &&
                          (a.R_cw - b.R_cw).cwiseAbs().maxCoeff() <= 1e-14 && same_matrix(a.t_cw, b.t_cw),
                      "camera.yaml: the camera changed on writing back");
      });
}
