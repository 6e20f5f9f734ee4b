// Fuzz target: what the fusion node does with each received DDS sample (live::PatientFusion: the
// input gate, the conversion into the estimator's types, the tracker) on arbitrary sequences of
// SessionInfo, ImuSample and Detection samples: NaN and infinities anywhere, huge or negative
// times, zero quaternions, wrong sensor ids, unknown flags and states, garbage subjects and cameras,
// the node's own clock stepping back. Must hold: no crash or UB; every ArmState published is finite
// and in order; every IMU sample is accepted or counted as rejected (NodeHealth's samples_rejected).
#include <armtrack/live/convert.hpp>
#include <armtrack/live/fusion.hpp>
#include <armtrack/live/session.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {

struct Bytes {
  const uint8_t* p;
  size_t n;
  uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  template <class T>
  T raw() {
    T v{};
    uint8_t b[sizeof(T)] = {};
    for (auto& x : b) x = byte();
    std::memcpy(&v, b, sizeof v);
    return v;
  }
  // A value near `nominal` most of the time, else one of the values that break code.
  double real(double nominal) {
    const uint8_t k = byte();
    constexpr double inf = std::numeric_limits<double>::infinity();
    switch (k % 16) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return inf;
      case 2:
        return -inf;
      case 3:
        return 0.0;
      case 4:
        return 1e308;
      case 5:
        return -1e308;
      case 6:
        return raw<double>();
      case 7:
        return std::numeric_limits<double>::denorm_min();
      default:
        return nominal + (static_cast<int>(byte()) - 128) * 1e-3 * (1 + std::abs(nominal));
    }
  }
  // A time near `nominal` ns most of the time, else an extreme one.
  int64_t time(int64_t nominal) {
    const uint8_t k = byte();
    switch (k % 12) {
      case 0:
        return std::numeric_limits<int64_t>::min();
      case 1:
        return std::numeric_limits<int64_t>::max();
      case 2:
        return 0;
      case 3:
        return -nominal;
      case 4:
        return raw<int64_t>();
      default:
        return nominal + (static_cast<int64_t>(byte()) - 64) * 1'000'000;
    }
  }
};

constexpr int64_t kStart = 1'767'000'000'000'000'000;  // ns, a session start

// ARMTRACK_FUZZ_TRACE=1 prints every sample offered (to read what a crashing input does).
const bool kTrace = std::getenv("ARMTRACK_FUZZ_TRACE") != nullptr;

armtrack_msg_SessionInfo session(Bytes& in, int64_t now) {
  live::SessionSpec spec;
  spec.patient_id = "P01";
  spec.camera.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  spec.camera.t_cw = Eigen::Vector3d(0, -1.4, 2.0);
  auto s = live::make_session_info(spec, "20260101T000000.000Z-0001", kStart);
  if (in.byte() & 1) live::set_text(s.session_id, "20260101T000000.000Z-0002");
  // Enumerations only take their declared values: Cyclone's deserializer refuses others.
  s.state = static_cast<armtrack_msg_SessionState>(in.byte() % 2);
  s.t_start_ns = (in.byte() & 1) ? in.time(kStart) : kStart;
  if (in.byte() & 1) {
    s.subject.upper_arm_length_m = in.real(0.3);
    s.subject.forearm_length_m = in.real(0.25);
    s.subject.p_shoulder_W = {in.real(0), in.real(0), in.real(1.4)};
    s.subject.forward_W = {in.real(0), in.real(1), in.real(0)};
    s.subject.imu_segment = static_cast<armtrack_msg_ImuSegment>(in.byte() % 2);
    s.subject.side = static_cast<armtrack_msg_Side>(in.byte() % 2);
  }
  if (in.byte() & 1) {
    for (double& k : s.camera.camera_matrix) k = in.real(k);
    for (double& d : s.camera.distortion) d = in.real(d);
    for (double& r : s.camera.R_cw) r = in.real(r);
    for (double& t : s.camera.t_cw) t = in.real(t);
    s.camera.image_width = in.raw<uint32_t>();
    s.camera.image_height = in.raw<uint32_t>();
  }
  s.imu_sensor_id = in.byte() % 3;
  s.playback = in.byte() & 1;
  s.paused = in.byte() & 1;
  s.playback_clock_offset_ns = (in.byte() & 1) ? in.time(0) : 0;
  (void)now;
  if (kTrace)
    std::fprintf(
        stderr,
        "session %s state %d start %lld upper %g fore %g shoulder %g %g %g fwd %g %g %g K %g %g %g %g %g "
        "dist %g %g %g %g %g t_cw %g %g %g %ux%u\n",
        s.session_id, s.state, static_cast<long long>(s.t_start_ns), s.subject.upper_arm_length_m,
        s.subject.forearm_length_m, s.subject.p_shoulder_W.x, s.subject.p_shoulder_W.y,
        s.subject.p_shoulder_W.z, s.subject.forward_W.x, s.subject.forward_W.y, s.subject.forward_W.z,
        s.camera.camera_matrix[0], s.camera.camera_matrix[1], s.camera.camera_matrix[2],
        s.camera.camera_matrix[4], s.camera.camera_matrix[5], s.camera.distortion[0], s.camera.distortion[1],
        s.camera.distortion[2], s.camera.distortion[3], s.camera.distortion[4], s.camera.t_cw[0],
        s.camera.t_cw[1], s.camera.t_cw[2], s.camera.image_width, s.camera.image_height);
  return s;
}

armtrack_msg_ImuSample imu(Bytes& in, int64_t now) {
  armtrack_msg_ImuSample s{};
  live::set_text(s.patient_id, "P01");
  s.sensor_id = in.byte() % 3;
  s.t_meas_ns = in.time(now);
  s.q_W_B = {in.real(1), in.real(0), in.real(0), in.real(0)};
  s.f_B = {in.real(0), in.real(0), in.real(9.81)};
  s.omega_B = {in.real(0), in.real(0), in.real(0)};
  s.has_magnetometer = in.byte() & 1;
  s.m_B = {in.real(0.2), in.real(0), in.real(0.4)};
  s.flags = in.raw<uint32_t>();
  if (kTrace)
    std::fprintf(stderr, "imu t %lld (now %lld) q %g %g %g %g f %g %g %g w %g %g %g\n",
                 static_cast<long long>(s.t_meas_ns), static_cast<long long>(now), s.q_W_B.w, s.q_W_B.x,
                 s.q_W_B.y, s.q_W_B.z, s.f_B.x, s.f_B.y, s.f_B.z, s.omega_B.x, s.omega_B.y, s.omega_B.z);
  return s;
}

armtrack_msg_Detection detection(Bytes& in, int64_t now) {
  armtrack_msg_Detection d{};
  live::set_text(d.patient_id, "P01");
  d.t_exposure_ns = in.time(now);
  d.state = static_cast<armtrack_msg_DetectionState>(in.byte() % 3);
  d.u_px = in.real(320);
  d.v_px = in.real(240);
  d.confidence = in.real(0.9);
  if (kTrace)
    std::fprintf(stderr, "detection t %lld (now %lld) state %d u %g v %g\n",
                 static_cast<long long>(d.t_exposure_ns), static_cast<long long>(now), d.state, d.u_px,
                 d.v_px);
  return d;
}

void check_state(const armtrack_msg_ArmState& s, uint64_t expected_sequence) {
  const auto finite3 = [](const armtrack_msg_Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  fuzz::require(finite3(s.p_wrist_W) && finite3(s.p_elbow_W) && finite3(s.p_shoulder_W),
                "fusion: an ArmState with a non-finite position was published");
  fuzz::require(std::isfinite(s.elbow_flexion_deg) && std::isfinite(s.shoulder_elevation_deg),
                "fusion: an ArmState with a non-finite angle was published");
  fuzz::require(s.sequence_number == expected_sequence, "fusion: ArmState sequence numbers out of order");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in{data, size};
  live::FusionOptions options;
  options.method = (in.byte() & 1) ? "auto" : "deterministic";
  live::PatientFusion fusion("P01", options);
  int64_t now = kStart + 1'000'000'000;
  uint64_t imu_offered = 0, accepted_or_rejected = 0, sequence = 0;
  std::string session_id;
  while (in.n > 0) {
    const uint8_t op = in.byte();
    now += (op & 0x80) ? -2'000'000'000 : 10'000'000;  // the wall clock steps back 2 s, or 10 ms on
    switch (op % 4) {
      case 0:
        if (fusion.on_session(session(in, now)) || fusion.session_id() != session_id) sequence = 0;
        session_id = fusion.session_id();
        break;
      case 1: {
        const auto before = fusion.imu_rejects().total();
        const bool open = fusion.session_open();
        const auto out = fusion.on_imu(imu(in, now), now, now);
        ++imu_offered;
        if (open) accepted_or_rejected += 1;
        if (out) {
          fuzz::require(fusion.imu_rejects().total() == before, "fusion: a rejected sample gave an ArmState");
          check_state(*out, sequence++);
          fusion.on_published(*out, now);
        }
        break;
      }
      case 2:
        fusion.on_detection(detection(in, now), now);
        break;
      default:
        for (const auto& h : fusion.health("fusion", now))
          fuzz::require(std::strlen(h.status) < sizeof h.status, "fusion: NodeHealth status not terminated");
    }
  }
  fuzz::require(fusion.imu_rejects().total() <= accepted_or_rejected, "fusion: more rejections than samples");
  (void)imu_offered;
  return 0;
}
