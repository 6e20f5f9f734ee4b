#include "messages.hpp"

namespace armtrack::bridge {
namespace {

Json vec3(const armtrack_msg_Vec3& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
template <std::size_t N>
Json array(const double (&a)[N]) {
  return Json(std::vector<double>(a, a + N));
}
/// Foxglove reads {sec, nsec} as a time; t_*_ns stays the exact integer of the IDL.
Json stamp(std::int64_t ns) { return {{"sec", ns / 1'000'000'000}, {"nsec", ns % 1'000'000'000}}; }

// JSON Schema of a value: object properties, array items, integer / number / boolean / string.
Json schema_of(const Json& v) {
  if (v.is_object()) {
    Json props = Json::object();
    for (const auto& [k, x] : v.items()) props[k] = schema_of(x);
    return {{"type", "object"}, {"properties", props}};
  }
  if (v.is_array()) return {{"type", "array"}, {"items", v.empty() ? Json::object() : schema_of(v.front())}};
  if (v.is_boolean()) return {{"type", "boolean"}};
  if (v.is_number_integer()) return {{"type", "integer"}};
  if (v.is_number()) return {{"type", "number"}};
  return {{"type", "string"}};
}

}  // namespace

Json to_json(const armtrack_msg_ImuSample& s) {
  return {{"patient_id", s.patient_id},
          {"session_id", s.session_id},
          {"sensor_id", s.sensor_id},
          {"sequence_number", s.sequence_number},
          {"t_meas_ns", s.t_meas_ns},
          {"stamp", stamp(s.t_meas_ns)},
          {"q_W_B", {{"w", s.q_W_B.w}, {"x", s.q_W_B.x}, {"y", s.q_W_B.y}, {"z", s.q_W_B.z}}},
          {"f_B", vec3(s.f_B)},
          {"omega_B", vec3(s.omega_B)},
          {"m_B", vec3(s.m_B)},
          {"has_magnetometer", s.has_magnetometer},
          {"flags", s.flags}};
}

Json to_json(const armtrack_msg_Detection& d) {
  return {{"patient_id", d.patient_id},
          {"session_id", d.session_id},
          {"camera_id", d.camera_id},
          {"frame_number", d.frame_number},
          {"t_exposure_ns", d.t_exposure_ns},
          {"stamp", stamp(d.t_exposure_ns)},
          {"exposure_duration_ns", d.exposure_duration_ns},
          {"state", static_cast<int>(d.state)},
          {"u_px", d.u_px},
          {"v_px", d.v_px},
          {"blob_area_px", d.blob_area_px},
          {"ellipse_major_px", d.ellipse_major_px},
          {"ellipse_minor_px", d.ellipse_minor_px},
          {"ellipse_angle_deg", d.ellipse_angle_deg},
          {"confidence", d.confidence}};
}

Json to_json(const armtrack_msg_ArmState& a) {
  return {{"patient_id", a.patient_id},
          {"session_id", a.session_id},
          {"sequence_number", a.sequence_number},
          {"t_meas_ns", a.t_meas_ns},
          {"stamp", stamp(a.t_meas_ns)},
          {"t_input_source_ns", a.t_input_source_ns},
          {"p_wrist_W", vec3(a.p_wrist_W)},
          {"p_elbow_W", vec3(a.p_elbow_W)},
          {"p_shoulder_W", vec3(a.p_shoulder_W)},
          {"v_wrist_W", vec3(a.v_wrist_W)},
          {"cov_wrist_W", array(a.cov_wrist_W)},
          {"elbow_flexion_deg", a.elbow_flexion_deg},
          {"shoulder_elevation_deg", a.shoulder_elevation_deg},
          {"shoulder_plane_deg", a.shoulder_plane_deg},
          {"shoulder_rotation_deg", a.shoulder_rotation_deg},
          {"method", static_cast<int>(a.method)},
          {"flags", a.flags},
          {"constraint_residual_m", a.constraint_residual_m},
          {"cov_elbow_W", array(a.cov_elbow_W)},
          {"track", static_cast<int>(a.track)},
          {"lag_s", a.lag_s}};
}

Json to_json(const armtrack_msg_NodeHealth& h) {
  return {{"node", h.node},
          {"topic", h.topic},
          {"patient_id", h.patient_id},
          {"t_ns", h.t_ns},
          {"stamp", stamp(h.t_ns)},
          {"reader", h.reader},
          {"rate_hz", h.rate_hz},
          {"expected_rate_hz", h.expected_rate_hz},
          {"samples", h.samples},
          {"deadline_missed", h.deadline_missed},
          {"alive", h.alive},
          {"matched", h.matched},
          {"samples_lost", h.samples_lost},
          {"samples_rejected", h.samples_rejected},
          {"latency_p50_us", h.latency_p50_us},
          {"latency_p99_us", h.latency_p99_us},
          {"latency_max_us", h.latency_max_us},
          {"alarms", h.alarms},
          {"status", h.status},
          {"lookalike_count", h.lookalike_count},
          {"lookalike_box_px", array(h.lookalike_box_px)}};
}

Json to_json(const armtrack_msg_SessionInfo& s) {
  const auto& sub = s.subject;
  const auto& c = s.camera;
  return {{"patient_id", s.patient_id},
          {"session_id", s.session_id},
          {"state", static_cast<int>(s.state)},
          {"t_start_ns", s.t_start_ns},
          {"t_end_ns", s.t_end_ns},
          {"subject",
           {{"upper_arm_length_m", sub.upper_arm_length_m},
            {"forearm_length_m", sub.forearm_length_m},
            {"p_shoulder_W", vec3(sub.p_shoulder_W)},
            {"imu_segment", static_cast<int>(sub.imu_segment)},
            {"side", static_cast<int>(sub.side)},
            {"forward_W", vec3(sub.forward_W)}}},
          {"camera",
           {{"camera_id", c.camera_id},
            {"image_width", c.image_width},
            {"image_height", c.image_height},
            {"camera_matrix", array(c.camera_matrix)},
            {"distortion", array(c.distortion)},
            {"R_cw", array(c.R_cw)},
            {"t_cw", array(c.t_cw)}}},
          {"imu_sensor_id", s.imu_sensor_id},
          {"software_version", s.software_version},
          {"pattern", s.pattern},
          {"playback", s.playback},
          {"playback_rate", s.playback_rate},
          {"paused", s.paused},
          {"playback_clock_offset_ns", s.playback_clock_offset_ns}};
}

std::string encode(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

std::string json_schema(const Json& example, const std::string& title) {
  Json s = schema_of(example);
  s["title"] = title;
  s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  return s.dump();
}

}  // namespace armtrack::bridge
