// Metrics as JSON (nlohmann-json; ordered keys, so that the file reads in the order below).
// Non-finite figures (a metric that could not be computed) are written as null.
#include <armtrack/store/report.hpp>
#include <armtrack/version.hpp>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace armtrack::store {
namespace {

using Json = nlohmann::ordered_json;

Json movement(const MovementMetrics& m) {
  return {{"t_start_s", m.t_start_s},
          {"t_end_s", m.t_end_s},
          {"elbow_flexion_rom_deg", m.elbow_flexion_rom_deg},
          {"elbow_flexion_min_deg", m.elbow_flexion_min_deg},
          {"elbow_flexion_max_deg", m.elbow_flexion_max_deg},
          {"shoulder_elevation_range_deg", m.shoulder_elevation_range_deg},
          {"shoulder_elevation_min_deg", m.shoulder_elevation_min_deg},
          {"shoulder_elevation_max_deg", m.shoulder_elevation_max_deg},
          {"wrist_path_length_m", m.wrist_path_length_m},
          {"movement_time_s", m.movement_time_s},
          {"mean_speed_mps", m.mean_speed_mps},
          {"peak_speed_mps", m.peak_speed_mps},
          {"velocity_peaks", m.velocity_peaks},
          {"sparc", m.sparc},
          {"ldlj", m.ldlj}};
}

Json intervals(const std::vector<Interval>& v) {
  Json o = Json::array();
  for (const auto& i : v) o.push_back({i.t_start_s, i.t_end_s});
  return o;
}

}  // namespace

std::string metrics_json(const SessionData& d, const SessionMetrics& m, const DataQuality& q) {
  const auto& s = d.session.meta;
  Json repetitions = Json::array();
  for (const auto& r : m.repetitions) repetitions.push_back(movement(r));
  const Json o = {{"armtrack_version", kVersion},
                  {"patient_id", s.patient_id},
                  {"session_id", s.session_id},
                  {"session_key", d.session.key},
                  {"status", to_string(d.session.status)},
                  {"pattern", s.pattern},
                  {"track", d.track},
                  {"t_start_ns", s.t_start_ns},
                  {"session", movement(m.session)},
                  {"cyclic", m.cyclic},
                  {"period_s", m.period_s},
                  {"repetitions", repetitions},
                  {"data_quality",
                   {{"duration_s", q.duration_s},
                    {"fraction_vision", q.fraction_vision},
                    {"fraction_occluded", q.fraction_occluded},
                    {"fraction_inertial", q.fraction_inertial},
                    {"occlusions", intervals(q.occlusions)},
                    {"degraded", intervals(q.degraded)},
                    {"imu_samples", q.imu_samples},
                    {"imu_gaps", q.imu_gaps},
                    {"detections", q.detections},
                    {"detections_ok", q.detections_ok},
                    {"arm_states", q.arm_states}}}};
  // Invalid UTF-8 in a stored string (a patient code is ASCII by rule) is replaced, never thrown on.
  return o.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
  }
  std::ofstream out(file, std::ios::trunc);
  if (!out) throw StoreError("cannot write " + file.string() + ": " + std::strerror(errno));
  out << text;
  out.close();
  if (!out) throw StoreError("writing " + file.string() + " failed (disk full?)");
}

}  // namespace armtrack::store
