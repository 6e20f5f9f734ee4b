#include <armtrack/io/session_folder.hpp>
#include <armtrack/store/import.hpp>
#include <armtrack/store/session_writer.hpp>

#include <chrono>
#include <cmath>
#include <optional>

namespace armtrack::store {
namespace {

ImuRecord imu_record(const est::ImuMeasurement& r, std::uint64_t seq, std::int64_t t_ns) {
  ImuRecord x;
  x.sequence_number = seq;
  x.t_meas_ns = x.t_recv_ns = t_ns;
  x.q_W_B = {r.q_W_B.w(), r.q_W_B.x(), r.q_W_B.y(), r.q_W_B.z()};
  x.f_B = {r.f_B.x(), r.f_B.y(), r.f_B.z()};
  x.omega_B = {r.omega_B.x(), r.omega_B.y(), r.omega_B.z()};
  x.has_magnetometer = r.m_B.has_value();
  if (r.m_B) x.m_B = {r.m_B->x(), r.m_B->y(), r.m_B->z()};
  x.flags = 7;
  return x;
}

DetectionRecord detection_record(const est::PixelDetection& r, std::uint64_t frame, std::int64_t t_ns) {
  DetectionRecord d;
  d.frame_number = frame;
  d.t_exposure_ns = d.t_recv_ns = t_ns;
  d.state = r.uv_px ? DetectionState::kOk : DetectionState::kOccluded;
  if (r.uv_px) d.u_px = r.uv_px->x(), d.v_px = r.uv_px->y(), d.confidence = 1.0;
  return d;
}

// The store keeps int64 nanoseconds since the epoch: a row's time must fit once shifted by t0.
// Rows carry no line numbers after reading; the row number is the data row (1 = first after the
// header).
template <class Rows>
void check_times(const Rows& rows, const std::filesystem::path& file, std::int64_t t0) {
  const double room_s = (static_cast<double>(INT64_MAX) - static_cast<double>(t0)) * 1e-9 * 0.99;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!(std::abs(rows[i].t) < room_s))
      throw io::FormatError(file.string() + ": row " + std::to_string(i + 1) + ": expected a time within " +
                            std::to_string(static_cast<long long>(room_s)) +
                            " s of the session start (nanoseconds since 1970 in 64 bits), got " +
                            std::to_string(rows[i].t) + " s");
}

}  // namespace

ImportResult import_session_folder(const std::filesystem::path& db, const std::filesystem::path& dir,
                                   const ImportOptions& options) {
  // Read everything first: a bad file stores nothing.
  const auto folder = io::read_session_folder(dir);
  std::vector<est::ArmEstimate> states;
  if (std::filesystem::exists(dir / "states.csv")) states = io::read_states_csv(dir / "states.csv");
  const std::int64_t t0 = options.t0_ns != 0 ? options.t0_ns
                                             : std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::system_clock::now().time_since_epoch())
                                                   .count();
  check_times(folder.imu, dir / "imu.csv", t0);
  check_times(folder.detections, dir / "detections.csv", t0);
  check_times(states, dir / "states.csv", t0);
  auto ns = [&](double t) { return t0 + static_cast<std::int64_t>(std::llround(t * 1e9)); };
  SessionMeta m;
  m.patient_id = options.patient_id;
  m.session_id = dir.lexically_normal().filename().string() + "-" + std::to_string(t0 / 1000000);
  m.t_start_ns = t0;
  m.subject = folder.subject;
  m.camera = folder.camera;
  m.software_version = options.software_version;
  m.pattern = options.pattern;
  WriterOptions wo;
  wo.overflow = OverflowPolicy::kBlock;
  SessionWriter w(db, wo);
  ImportResult result;
  result.session_id = m.session_id;
  result.key = w.open_session(m);
  std::uint64_t seq = 0;
  for (const auto& r : folder.imu) w.append(result.key, imu_record(r, seq++, ns(r.t)));
  seq = 0;
  for (const auto& r : folder.detections) w.append(result.key, detection_record(r, seq++, ns(r.t)));
  for (const auto& e : states) w.append(result.key, from_estimate(e, t0));
  w.close_session(result.key, folder.imu.empty() ? t0 : ns(folder.imu.back().t));
  w.flush();
  if (!w.error().empty()) throw StoreError(w.error());
  result.imu = folder.imu.size();
  result.detections = folder.detections.size();
  result.states = states.size();
  return result;
}

}  // namespace armtrack::store
