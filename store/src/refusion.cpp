#include <armtrack/estimator/batch.hpp>
#include <armtrack/store/export.hpp>
#include <armtrack/store/refusion.hpp>

#include <algorithm>
#include <chrono>

namespace armtrack::store {

const char* method_name(est::Method m) {
  switch (m) {
    case est::Method::kDeterministic:
      return "deterministic";
    case est::Method::kInertial:
      return "inertial";
    case est::Method::kEkf:
      return "ekf";
    case est::Method::kEkfLm:
      return "ekf-lm";
  }
  return "?";
}

std::optional<est::Method> parse_method(const std::string& n) {
  for (auto m : {est::Method::kDeterministic, est::Method::kInertial, est::Method::kEkf, est::Method::kEkfLm})
    if (n == method_name(m)) return m;
  return std::nullopt;
}

RefusionResult refuse_session(Database& db, SessionKey key, const RefusionOptions& o) {
  const auto data = load_session(db, key, "");
  if (data.imu.empty()) throw StoreError("session " + std::to_string(key) + " has no IMU samples to fuse");
  const auto& meta = data.session.meta;
  auto sec = [&](std::int64_t t) { return static_cast<double>(t - data.t0_ns) * 1e-9; };
  std::vector<est::ImuMeasurement> imu;
  imu.reserve(data.imu.size());
  for (const auto& r : data.imu) {
    est::ImuMeasurement m;
    m.t = sec(r.t_meas_ns);
    m.q_W_B = Eigen::Quaterniond(r.q_W_B[0], r.q_W_B[1], r.q_W_B[2], r.q_W_B[3]).normalized();
    m.f_B = Eigen::Vector3d(r.f_B[0], r.f_B[1], r.f_B[2]);
    m.omega_B = Eigen::Vector3d(r.omega_B[0], r.omega_B[1], r.omega_B[2]);
    if (r.has_magnetometer) m.m_B = Eigen::Vector3d(r.m_B[0], r.m_B[1], r.m_B[2]);
    imu.push_back(m);
  }
  std::vector<est::PixelDetection> dets;
  for (const auto& r : data.detections) {
    est::PixelDetection p;
    p.t = sec(r.t_exposure_ns);
    if (r.state == DetectionState::kOk) p.uv_px = Eigen::Vector2d(r.u_px, r.v_px);
    dets.push_back(p);
  }
  est::TrackerOptions topt;
  topt.method =
      o.method.value_or(meta.subject.imu_segment == est::ImuSegment::kUpperArm ? est::Method::kDeterministic
                                                                               : est::Method::kEkfLm);
  const bool smooth = o.smooth && topt.method != est::Method::kDeterministic;
  const auto t0 = std::chrono::steady_clock::now();
  est::BatchResult fused;
  try {
    fused = est::fuse_session(imu, dets, meta.camera, meta.subject, topt, smooth);
  } catch (const std::exception& e) {
    throw StoreError(std::string("re-fusion of session ") + std::to_string(key) + " failed: " + e.what());
  }
  RefusionResult res;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.method = std::string(method_name(topt.method)) + (smooth ? "+smooth" : "");
  std::vector<ArmStateRecord> rows;
  rows.reserve(fused.estimates.size());
  std::uint64_t seq = 0;
  for (const auto& e : fused.estimates) {
    auto r = from_estimate(e, data.t0_ns);
    r.sequence_number = seq++;
    r.method = smooth ? 4 : static_cast<std::int32_t>(topt.method);  // IDL EstimationMethod
    rows.push_back(r);
  }
  res.track_name = o.name;
  if (res.track_name.empty()) res.track_name = "refusion-" + std::to_string(db.tracks(key).size());
  std::string settings = "--method " + std::string(method_name(topt.method)) + (smooth ? " --smooth" : "");
  res.track_id = db.add_track(key, res.track_name, res.method, settings, rows);
  res.states = rows.size();
  return res;
}

std::string report_track(Database& db, SessionKey key, std::optional<RefusionResult>* made,
                         std::string* why_not) {
  const auto tracks = db.tracks(key);
  std::string newest;  // the newest track with states
  for (auto it = tracks.rbegin(); it != tracks.rend(); ++it) {
    if (it->samples == 0) continue;
    if (it->method.find("+smooth") != std::string::npos) return it->name;
    if (newest.empty()) newest = it->name;
  }
  if (newest.empty() && !tracks.empty()) newest = tracks.back().name;
  const bool tried =
      std::any_of(tracks.begin(), tracks.end(), [](const TrackRow& t) { return t.name == "smoothed"; });
  const auto s = db.session(key);
  // Still recording: a smoothed track now would be stale. Upper arm: the deterministic method has
  // no smoother. Tried before (an empty "smoothed" track): the streams cannot give one.
  if (tried || !s || s->status == SessionStatus::kOpen ||
      s->meta.subject.imu_segment != est::ImuSegment::kForearm)
    return newest;
  try {
    RefusionOptions o;
    o.smooth = true;
    o.name = "smoothed";
    *made = refuse_session(db, key, o);
    if ((*made)->states == 0) {
      made->reset();  // stored empty (so it is not tried again), but nothing to report from
      *why_not = "the smoother gave no states (no usable detections?)";
      return newest;
    }
    return (*made)->track_name;
  } catch (const std::exception& e) {
    *why_not = e.what();
    return newest;
  }
}

}  // namespace armtrack::store
