// Fuzz target: the DBC parser (imu::parse_dbc). Must hold: a DbcError names SOURCE:LINE:COLUMN; a
// parsed signal fits its message's frame (1..64 bits inside 64 bytes), and encoding a raw value then
// decoding it gives the value back (within the signal's bits, sign-extended when signed).
#include <armtrack/imu/dbc.hpp>

#include <array>
#include <cstring>
#include <string>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {
// The raw value a signal of `s.length` bits holds after encoding `raw`.
int64_t expected_raw(const imu::DbcSignal& s, int64_t raw) {
  if (s.length >= 64) return raw;
  const uint64_t mask = (uint64_t{1} << s.length) - 1;
  uint64_t v = static_cast<uint64_t>(raw) & mask;
  if (s.is_signed && ((v >> (s.length - 1)) & 1u)) v |= ~mask;
  return static_cast<int64_t>(v);
}

void check_signal(const imu::DbcSignal& s, uint64_t seed) {
  fuzz::require(s.length >= 1 && s.length <= 64,
                "signal '" + s.name + "' of " + std::to_string(s.length) + " bits");
  fuzz::require(s.end_byte >= 1 && s.end_byte <= 64,
                "signal '" + s.name + "' needs " + std::to_string(s.end_byte) + " bytes");
  std::array<uint8_t, 64> payload{};
  std::memset(payload.data(), static_cast<int>(seed & 0xFF), payload.size());
  const auto raw = static_cast<int64_t>(seed * 0x9E3779B97F4A7C15ull);
  imu::encode_raw(s, raw, payload);
  const int64_t back =
      imu::decode_raw(s, std::span<const uint8_t>(payload.data(), static_cast<size_t>(s.end_byte)));
  fuzz::require(back == expected_raw(s, raw), "signal '" + s.name + "' does not decode what was encoded");
  // physical -> raw never leaves the signal's range, whatever the value (NaN, inf, huge).
  for (double x : {0.0, 1e308, -1e308, s.maximum, s.minimum}) {
    const int64_t r = imu::physical_to_raw(s, x);
    fuzz::require(expected_raw(s, r) == r || s.length == 64,
                  "physical_to_raw out of range for '" + s.name + "'");
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  imu::Dbc dbc;
  try {
    dbc = imu::parse_dbc(text, "fuzz.dbc");
  } catch (const imu::DbcError& e) {
    fuzz::require_place(e.what(), "fuzz.dbc", "parse_dbc");
    return 0;
  }
  uint64_t seed = size;
  for (const auto& m : dbc.messages) {
    fuzz::require(m.dlc >= 0 && m.dlc <= 64,
                  "message '" + m.name + "' of " + std::to_string(m.dlc) + " bytes");
    fuzz::require(m.extended ? m.id <= 0x1FFFFFFFu : m.id <= 0x1FFFFFFFu, "message id out of range");
    for (const auto& s : m.signals) check_signal(s, seed++);
  }
  return 0;
}
