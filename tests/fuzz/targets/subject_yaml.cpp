// Fuzz target: subject.yaml (io::read_subject_yaml), with write_subject_yaml round trip.
#include "io_roundtrip.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::io_roundtrip(
      data, size, "subject.yaml", [](const auto& p) { return io::read_subject_yaml(p); },
      [](const auto& p, const auto& s) { io::write_subject_yaml(p, s); },
      [](const est::Subject& a, const est::Subject& b) {
        using fuzz::same_bits;
        using fuzz::same_matrix;
        fuzz::require(same_bits(a.upper_arm_length, b.upper_arm_length) &&
                          same_bits(a.forearm_length, b.forearm_length) &&
                          same_matrix(a.p_shoulder_W, b.p_shoulder_W) && a.imu_segment == b.imu_segment &&
                          a.side == b.side && (a.forward_W - b.forward_W).cwiseAbs().maxCoeff() <= 1e-15,
                      "subject.yaml: the subject changed on writing back");
      });
}
