// Fuzz target: colour_samples.csv of the offline vision tools (vision::read_colour_samples_csv),
// with write_colour_samples_csv round trip.
#include <armtrack/vision/frames_csv.hpp>

#include <cmath>

#include "../fuzz_support.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch("colour_samples.csv", data, size);
  std::vector<vision::ColourSample> rows;
  try {
    rows = vision::read_colour_samples_csv(path);
  } catch (const vision::VisionError& e) {
    fuzz::require_place(e.what(), path.string(), "colour_samples.csv");
    return 0;
  }
  for (const auto& r : rows)
    fuzz::require(r.frame >= 0 && std::isfinite(r.p_px.x) && std::isfinite(r.p_px.y),
                  "colour_samples.csv: a row with a bad frame or point kept");
  const auto again_path = fuzz::scratch_dir() / "again-colour_samples.csv";
  vision::write_colour_samples_csv(again_path, rows);
  std::vector<vision::ColourSample> again;
  try {
    again = vision::read_colour_samples_csv(again_path);
  } catch (const vision::VisionError& e) {
    fuzz::fail(std::string("colour_samples.csv: what the writer wrote does not read back: ") + e.what());
  }
  fuzz::require(again.size() == rows.size(), "colour_samples.csv: rows lost on writing back");
  for (size_t i = 0; i < rows.size(); ++i)
    fuzz::require(again[i].frame == rows[i].frame && fuzz::same_bits(again[i].p_px.x, rows[i].p_px.x) &&
                      fuzz::same_bits(again[i].p_px.y, rows[i].p_px.y),
                  "colour_samples.csv: row " + std::to_string(i + 1) + " changed on writing back");
  return 0;
}
