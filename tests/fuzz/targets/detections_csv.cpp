// Fuzz target: detections.csv (io::read_detections_csv), with write_detections_csv round trip.
#include "io_roundtrip.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::io_roundtrip(
      data, size, "detections.csv", [](const auto& p) { return io::read_detections_csv(p); },
      [](const auto& p, const auto& rows) { io::write_detections_csv(p, rows); },
      [](const auto& a, const auto& b) {
        fuzz::same_rows(a, b, "detections.csv",
                        [](const est::PixelDetection& x, const est::PixelDetection& y) {
                          return fuzz::same_bits(x.t, y.t) && x.uv_px.has_value() == y.uv_px.has_value() &&
                                 (!x.uv_px || fuzz::same_matrix(*x.uv_px, *y.uv_px));
                        });
      });
}
