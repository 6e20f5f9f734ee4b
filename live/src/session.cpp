#include <armtrack/live/convert.hpp>
#include <armtrack/live/session.hpp>
#include <armtrack/qos/profiles.hpp>
#include <armtrack/version.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <stdexcept>

namespace armtrack::live {

namespace {
std::tm utc(int64_t t_ns) {
  const std::time_t secs = static_cast<std::time_t>(t_ns / 1000000000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  return tm;
}
}  // namespace

std::string make_session_id(int64_t t_start_ns) {
  const std::tm tm = utc(t_start_ns);
  const int ms = static_cast<int>((t_start_ns / 1000000) % 1000);
  std::random_device rd;  // /dev/urandom: distinct across processes started together
  const unsigned tag = rd() & 0xffffu;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d%02d%02dT%02d%02d%02d.%03dZ-%04x", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms, tag);
  return buf;
}

bool valid_session_id(const std::string& id) {
  // YYYYMMDDTHHMMSS.mmmZ-xxxx
  if (id.size() != 25) return false;
  for (size_t i = 0; i < id.size(); ++i) {
    const char c = id[i];
    const bool ok = i == 8    ? c == 'T'
                    : i == 15 ? c == '.'
                    : i == 19 ? c == 'Z'
                    : i == 20 ? c == '-'
                    : i > 20  ? std::isxdigit(static_cast<unsigned char>(c)) != 0
                              : std::isdigit(static_cast<unsigned char>(c)) != 0;
    if (!ok) return false;
  }
  return true;
}

armtrack_msg_SessionInfo make_session_info(const SessionSpec& spec, const std::string& session_id,
                                           int64_t t_start_ns) {
  if (!qos::valid_patient_code(spec.patient_id))
    throw std::invalid_argument("patient code '" + spec.patient_id +
                                "' is not valid: expected 1 to 64 characters from A-Z a-z 0-9 _ -");
  armtrack_msg_SessionInfo s{};
  set_text(s.patient_id, spec.patient_id);
  set_text(s.session_id, session_id);
  s.state = armtrack_msg_SESSION_OPEN;
  s.t_start_ns = t_start_ns;
  s.t_end_ns = 0;
  s.subject = to_msg(spec.subject);
  s.camera = to_msg(spec.camera, spec.camera_id);
  s.imu_sensor_id = spec.imu_sensor_id;
  set_text(s.software_version, kVersion);
  set_text(s.pattern, spec.pattern);
  s.playback = false;
  s.playback_rate = 0.0;
  s.paused = false;
  s.playback_clock_offset_ns = 0;
  return s;
}

armtrack_msg_SessionInfo closed(const armtrack_msg_SessionInfo& open, int64_t t_end_ns) {
  armtrack_msg_SessionInfo s = open;
  s.state = armtrack_msg_SESSION_CLOSED;
  s.t_end_ns = t_end_ns;
  return s;
}

namespace {
template <size_t N>
bool finite_all(const double (&a)[N]) {
  for (double x : a)
    if (!std::isfinite(x)) return false;
  return true;
}
// A room-sized setup: points within 100 m of the world origin, intrinsics within 10^6 px (finite
// values beyond these overflow the projection and the filter's arithmetic).
constexpr double kMaxDistance = 100.0;  // m
constexpr double kMaxPixels = 1e6;      // px
constexpr double kMaxDistortion = 1e3;
std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string subject_problem(const armtrack_msg_SubjectModel& m) {
  if (!(m.upper_arm_length_m > 0 && m.upper_arm_length_m < 2))
    return "upper arm length " + number(m.upper_arm_length_m) + " m is not in (0, 2) m";
  if (!(m.forearm_length_m > 0 && m.forearm_length_m < 2))
    return "forearm length " + number(m.forearm_length_m) + " m is not in (0, 2) m";
  if (!finite(m.p_shoulder_W) || !within(m.p_shoulder_W, kMaxDistance))
    return "the shoulder position is not a finite point within 100 m of the world origin";
  if (!finite(m.forward_W) || std::hypot(m.forward_W.x, m.forward_W.y) < 1e-3)
    return "the facing direction is not a finite vector with a horizontal part";
  return "";
}

std::string camera_problem(const armtrack_msg_CameraCalibration& c) {
  if (c.image_width == 0 || c.image_height == 0 || c.image_width > 16384 || c.image_height > 16384)
    return "camera image " + std::to_string(c.image_width) + "x" + std::to_string(c.image_height) +
           " is not 1..16384 px a side";
  if (!finite_all(c.camera_matrix) || !finite_all(c.distortion) || !finite_all(c.R_cw) || !finite_all(c.t_cw))
    return "the camera calibration has a non-finite number";
  const double* K = c.camera_matrix;
  if (!(K[0] > 0 && K[4] > 0) || K[3] != 0 || K[6] != 0 || K[7] != 0 || std::abs(K[8] - 1) > 1e-9)
    return "the camera matrix is not [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0";
  if (!(K[0] >= 1 && K[4] >= 1) || std::abs(K[0]) > kMaxPixels || std::abs(K[1]) > kMaxPixels ||
      std::abs(K[2]) > kMaxPixels || std::abs(K[4]) > kMaxPixels || std::abs(K[5]) > kMaxPixels)
    return "the camera matrix has a focal length outside 1..10^6 px or a centre beyond 10^6 px";
  for (double d : c.distortion)
    if (std::abs(d) > kMaxDistortion) return "a distortion coefficient is beyond +-1000";
  for (double t : c.t_cw)
    if (std::abs(t) > kMaxDistance) return "the camera translation t_cw is beyond 100 m";
  const double* R = c.R_cw;
  double orth = 0;  // |R R^T - I|, row-major
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double d = R[3 * i] * R[3 * j] + R[3 * i + 1] * R[3 * j + 1] + R[3 * i + 2] * R[3 * j + 2];
      orth = std::max(orth, std::abs(d - (i == j ? 1.0 : 0.0)));
    }
  const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
  if (orth > 1e-3 || det < 0) return "the camera rotation R_cw is not a rotation matrix";
  return "";
}
}  // namespace

std::string session_problem(const armtrack_msg_SessionInfo& s) {
  // Sample times are compared with the start in integer nanoseconds: keep it far from overflow
  // (2^62 ns is the year 2116).
  if (!(s.t_start_ns > 0 && s.t_start_ns < (int64_t{1} << 62)))
    return "start time " + std::to_string(s.t_start_ns) + " ns is not a time since 1970";
  if (s.playback &&
      !(s.playback_clock_offset_ns > -(int64_t{1} << 62) && s.playback_clock_offset_ns < (int64_t{1} << 62)))
    return "playback clock offset " + std::to_string(s.playback_clock_offset_ns) + " ns is out of range";
  if (s.playback && !(std::isfinite(s.playback_rate) && s.playback_rate >= 0))
    return "playback rate " + number(s.playback_rate) + " is not a finite rate >= 0";
  if (auto p = subject_problem(s.subject); !p.empty()) return p;
  return camera_problem(s.camera);
}

std::string format_utc(int64_t t_ns) {
  const std::tm tm = utc(t_ns);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>((t_ns / 1000000) % 1000));
  return buf;
}

}  // namespace armtrack::live
