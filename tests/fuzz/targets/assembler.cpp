// Fuzz target: the CAN frame assembler (imu::SampleAssembler) on arbitrary frame sequences: ids
// (the Xsens ones and any other, standard and extended), lengths 0..64, CAN FD and remote flags,
// error frames, any payload, host times going back. Must hold: every frame is counted once, samples
// come out with increasing sequence numbers and non-decreasing device time, and every field of an
// emitted sample is a finite number (the DBC's scales are finite).
#include <armtrack/imu/assembler.hpp>

#include <cmath>
#include <string>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {
// The Xsens identifiers (and two that are not), so that the fuzzer reaches whole groups quickly.
constexpr uint32_t kIds[] = {5, 6, 17, 33, 50, 52, 65, 1, 2, 49, 51, 0x7FF, 0x1234};

struct Bytes {
  const uint8_t* p;
  size_t n;
  uint8_t take() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
};

const imu::SignalMap& map_without_counter() {
  static const imu::SignalMap m = [] {
    imu::SignalMap x = imu::xsens_signal_map();
    x[imu::Field::kGroupCounter] = {};
    return x;
  }();
  return m;
}

bool finite(const imu::ImuSample& s) {
  return std::isfinite(s.t_device) && std::isfinite(s.t_meas) && s.q_W_B.coeffs().allFinite() &&
         s.f_B.allFinite() && s.omega_B.allFinite() && s.m_B.allFinite();
}

struct Checker {
  bool have = false;
  uint64_t last_seq = 0;
  double last_device = 0;
  uint64_t emitted = 0;
  void operator()(const imu::ImuSample& s) {
    ++emitted;
    fuzz::require(finite(s), "assembler: a sample with a non-finite field");
    if (have) {
      fuzz::require(s.sequence > last_seq, "assembler: sequence " + std::to_string(s.sequence) + " after " +
                                               std::to_string(last_seq));
      fuzz::require(s.t_device >= last_device, "assembler: device time went back");
    }
    have = true;
    last_seq = s.sequence;
    last_device = s.t_device;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in{data, size};
  const uint8_t mode = in.take();
  // Copies of two resolved assemblers (resolving the mapping each run would be most of the time).
  static const imu::SampleAssembler with_counter;
  static const imu::SampleAssembler without_counter(imu::xsens_dbc(), map_without_counter());
  imu::SampleAssembler a = (mode & 1) ? without_counter : with_counter;
  Checker check;
  imu::ImuSample out;
  uint64_t pushed = 0;
  double t = 1.7e9;
  while (in.n > 0) {
    imu::CanFrame f;
    const uint8_t flags = in.take();
    f.extended = flags & 1;
    f.fd = flags & 2;
    f.rtr = flags & 4;
    f.error = flags & 8;
    f.fd_flags = static_cast<uint8_t>((flags >> 5) & 3);
    if (flags & 16) {
      f.id = kIds[in.take() % std::size(kIds)];
    } else {
      f.id = static_cast<uint32_t>(in.take()) << 8 | in.take();
      if (f.extended)
        f.id = (f.id << 16 | static_cast<uint32_t>(in.take()) << 8 | in.take()) & 0x1FFFFFFFu;
      else
        f.id &= 0x7FFu;
    }
    f.len = static_cast<uint8_t>(in.take() % 65);
    for (size_t i = 0; i < f.len; ++i) f.data[i] = in.take();
    t += (static_cast<int>(in.take()) - 16) * 1e-4;  // mostly forward, sometimes back
    f.t_host = t;
    f.has_timestamp = true;
    ++pushed;
    if (a.push(f, out)) check(out);
  }
  if (a.flush(out)) check(out);
  const auto& st = a.stats();
  fuzz::require(st.frames == pushed, "assembler: frames counted != frames pushed");
  fuzz::require(st.samples == check.emitted, "assembler: samples counted != samples emitted");
  fuzz::require(st.incomplete <= st.samples, "assembler: more incomplete samples than samples");
  fuzz::require(st.unknown_id + st.short_frames + st.error_frames + st.orphan_frames <= st.frames,
                "assembler: more frames dropped than offered");
  return 0;
}
