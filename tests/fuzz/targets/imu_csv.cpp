// Fuzz target: imu.csv (io::read_imu_csv), with write_imu_csv round trip.
#include <cmath>

#include "io_roundtrip.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::io_roundtrip(
      data, size, "imu.csv", [](const auto& p) { return io::read_imu_csv(p); },
      [](const auto& p, const auto& rows) { io::write_imu_csv(p, rows); },
      [](const auto& a, const auto& b) {
        fuzz::same_rows(a, b, "imu.csv", [](const est::ImuMeasurement& x, const est::ImuMeasurement& y) {
          // The reader renormalises the quaternion: a second pass may move it by an ulp or two.
          const bool q = (x.q_W_B.coeffs() - y.q_W_B.coeffs()).cwiseAbs().maxCoeff() <= 1e-15;
          const bool m =
              x.m_B.has_value() == y.m_B.has_value() && (!x.m_B || fuzz::same_matrix(*x.m_B, *y.m_B));
          return fuzz::same_bits(x.t, y.t) && q && fuzz::same_matrix(x.f_B, y.f_B) &&
                 fuzz::same_matrix(x.omega_B, y.omega_B) && m && std::abs(x.q_W_B.norm() - 1.0) < 1e-12;
        });
      });
}
