// Fuzz target: the candump log line reader (imu::parse_candump_line) and, through a file, the
// CandumpSource that replays a log. Must hold: a rejected line says the column; an accepted frame
// is well formed (length within its kind, flags consistent) and formats back into a line that parses
// into the same frame; the source skips and counts malformed lines and never stops early.
#include <armtrack/imu/candump.hpp>

#include <cstring>
#include <string>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {
bool same_frame(const imu::CanFrame& a, const imu::CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.fd == b.fd && a.rtr == b.rtr && a.error == b.error &&
         a.fd_flags == b.fd_flags && a.len == b.len && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

void check_line(std::string_view line) {
  std::string error, iface;
  const auto f = imu::parse_candump_line(line, &error, &iface);
  if (!f) {
    fuzz::require(error.rfind("column ", 0) == 0,
                  "candump: a rejected line must say the column, got '" + error + "'");
    return;
  }
  fuzz::require(f->len <= (f->fd ? 64 : 8), "candump: frame of " + std::to_string(f->len) + " bytes");
  fuzz::require(!(f->fd && f->rtr), "candump: a CAN FD frame cannot be a remote frame");
  fuzz::require(f->extended ? f->id <= 0x1FFFFFFFu : f->id <= 0x7FFu || f->error, "candump: id out of range");
  const std::string again = imu::format_candump_line(*f, iface);
  std::string error2;
  const auto g = imu::parse_candump_line(again, &error2);
  fuzz::require(g.has_value(), "candump: formatted line '" + again + "' does not parse: " + error2);
  fuzz::require(same_frame(*f, *g),
                "candump: '" + std::string(line) + "' -> '" + again + "' is another frame");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  size_t lines = 0;
  for (size_t b = 0; b <= text.size();) {
    size_t e = text.find('\n', b);
    if (e == std::string_view::npos) e = text.size();
    check_line(text.substr(b, e - b));
    ++lines;
    b = e + 1;
  }
  // The same text as a log file: every line is either a frame or counted as malformed.
  const auto path = fuzz::write_scratch("fuzz.log", data, size);
  imu::CandumpSource source(path.string());
  imu::CanFrame f;
  uint64_t frames = 0;
  while (source.read(f, std::chrono::milliseconds(0)) == imu::ReadStatus::kOk) ++frames;
  fuzz::require(frames == source.health().frames, "candump source: frames delivered != counted");
  fuzz::require(frames + source.health().malformed <= lines, "candump source: more frames than lines");
  return 0;
}
