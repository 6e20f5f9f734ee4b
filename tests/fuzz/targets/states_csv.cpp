// Fuzz target: states.csv (io::read_states_csv), with write_states_csv round trip.
#include "io_roundtrip.hpp"

using namespace armtrack;

namespace {
bool same(const est::ArmEstimate& x, const est::ArmEstimate& y) {
  using fuzz::same_bits;
  using fuzz::same_matrix;
  return same_bits(x.t, y.t) && same_matrix(x.p_wrist_W, y.p_wrist_W) &&
         same_matrix(x.p_elbow_W, y.p_elbow_W) && same_matrix(x.p_shoulder_W, y.p_shoulder_W) &&
         same_matrix(x.v_wrist_W, y.v_wrist_W) && same_matrix(x.cov_wrist_W, y.cov_wrist_W) &&
         same_bits(x.angles.elbow_flexion_deg, y.angles.elbow_flexion_deg) &&
         same_bits(x.angles.shoulder_elevation_deg, y.angles.shoulder_elevation_deg) &&
         same_bits(x.angles.shoulder_plane_deg, y.angles.shoulder_plane_deg) &&
         same_bits(x.angles.shoulder_rotation_deg, y.angles.shoulder_rotation_deg) && x.mode == y.mode &&
         x.vision_used == y.vision_used && x.outlier_rejected == y.outlier_rejected &&
         same_bits(x.constraint_residual_m, y.constraint_residual_m);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::io_roundtrip(
      data, size, "states.csv", [](const auto& p) { return io::read_states_csv(p); },
      [](const auto& p, const auto& rows) { io::write_states_csv(p, rows); },
      [](const auto& a, const auto& b) { fuzz::same_rows(a, b, "states.csv", same); });
}
