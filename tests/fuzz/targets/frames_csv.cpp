// Fuzz target: frames.csv of the offline vision tools (vision::read_frames_csv), with
// write_frames_csv round trip.
#include <armtrack/vision/frames_csv.hpp>

#include <cmath>

#include "../fuzz_support.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch("frames.csv", data, size);
  std::vector<vision::FrameTime> rows;
  try {
    rows = vision::read_frames_csv(path);
  } catch (const vision::VisionError& e) {
    fuzz::require_place(e.what(), path.string(), "frames.csv");
    return 0;
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    fuzz::require(std::isfinite(rows[i].t) && rows[i].frame >= 0,
                  "frames.csv: a row with a bad frame or time kept");
    fuzz::require(i == 0 || rows[i].t > rows[i - 1].t, "frames.csv: time not increasing");
  }
  const auto again_path = fuzz::scratch_dir() / "again-frames.csv";
  vision::write_frames_csv(again_path, rows);
  std::vector<vision::FrameTime> again;
  try {
    again = vision::read_frames_csv(again_path);
  } catch (const vision::VisionError& e) {
    fuzz::fail(std::string("frames.csv: what the writer wrote does not read back: ") + e.what());
  }
  fuzz::require(again.size() == rows.size(), "frames.csv: rows lost on writing back");
  for (size_t i = 0; i < rows.size(); ++i)
    fuzz::require(again[i].frame == rows[i].frame && fuzz::same_bits(again[i].t, rows[i].t),
                  "frames.csv: row " + std::to_string(i + 1) + " changed on writing back");
  return 0;
}
