// Loading a session for export, and the folder export through armtrack_io.
#include <armtrack/io/session_folder.hpp>
#include <armtrack/store/export.hpp>

namespace armtrack::store {
namespace fs = std::filesystem;

std::optional<ExportFormat> parse_export_format(const std::string& name) {
  if (name == "folder") return ExportFormat::kFolder;
  if (name == "csv") return ExportFormat::kCsv;
  if (name == "trc") return ExportFormat::kTrc;
  if (name == "mot") return ExportFormat::kMot;
  if (name == "c3d") return ExportFormat::kC3d;
  if (name == "mcap") return ExportFormat::kMcap;
  return std::nullopt;
}

SessionData load_session(const Database& db, SessionKey key, const std::string& track, bool every_stream) {
  SessionData d;
  auto s = db.session(key);
  if (!s) throw StoreError(db.path().string() + ": no session " + std::to_string(key));
  d.session = *s;
  d.imu = db.imu(key);
  d.detections = db.detections(key);
  if (auto t = db.track(key, track)) {
    d.track = t->name;
    d.states = db.arm_states(t->id);
  } else if (!track.empty()) {
    throw StoreError(db.path().string() + ": session " + std::to_string(key) + " has no track '" + track +
                     "'");
  }
  if (every_stream) {
    d.health = db.health(key);
    for (const auto& t : db.tracks(key))
      d.tracks.push_back({t, t.name == d.track ? d.states : db.arm_states(t.id)});
  }
  d.t0_ns = s->meta.t_start_ns;
  auto earlier = [&](std::int64_t t) {
    if (d.t0_ns == 0 || t < d.t0_ns) d.t0_ns = t;
  };
  if (!d.imu.empty()) earlier(d.imu.front().t_meas_ns);
  if (!d.detections.empty()) earlier(d.detections.front().t_exposure_ns);
  if (!d.states.empty()) earlier(d.states.front().t_meas_ns);
  return d;
}

void export_session(const SessionData& data, ExportFormat format, const fs::path& out) {
  switch (format) {
    case ExportFormat::kFolder:
      return export_folder(data, out);
    case ExportFormat::kCsv:
      return export_csv(data, out);
    case ExportFormat::kTrc:
      return export_trc(data, out);
    case ExportFormat::kMot:
      return export_mot(data, out);
    case ExportFormat::kC3d:
      return export_c3d(data, out);
    case ExportFormat::kMcap:
      return export_mcap(data, out);
  }
}

SessionData export_session(const Database& db, SessionKey key, ExportFormat format, const fs::path& out,
                           const std::string& track) {
  auto data = load_session(db, key, track, format == ExportFormat::kMcap);
  export_session(data, format, out);
  return data;
}

// The interchange folder: t in seconds from t0 (the IDL's epoch ns do not fit a double exactly).
void export_folder(const SessionData& d, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw StoreError("cannot create the folder " + dir.string() + ": " + ec.message());
  auto sec = [&](std::int64_t t) { return static_cast<double>(t - d.t0_ns) * 1e-9; };
  io::SessionFolder f;
  for (const auto& r : d.imu) {
    est::ImuMeasurement m;
    m.t = sec(r.t_meas_ns);
    m.q_W_B = Eigen::Quaterniond(r.q_W_B[0], r.q_W_B[1], r.q_W_B[2], r.q_W_B[3]);
    m.f_B = Eigen::Vector3d(r.f_B[0], r.f_B[1], r.f_B[2]);
    m.omega_B = Eigen::Vector3d(r.omega_B[0], r.omega_B[1], r.omega_B[2]);
    if (r.has_magnetometer) m.m_B = Eigen::Vector3d(r.m_B[0], r.m_B[1], r.m_B[2]);
    f.imu.push_back(m);
  }
  for (const auto& r : d.detections) {
    est::PixelDetection p;
    p.t = sec(r.t_exposure_ns);
    if (r.state == DetectionState::kOk) p.uv_px = Eigen::Vector2d(r.u_px, r.v_px);
    f.detections.push_back(p);
  }
  f.camera = d.session.meta.camera;
  f.subject = d.session.meta.subject;
  try {
    io::write_session_folder(dir, f);
    if (!d.states.empty()) {
      std::vector<est::ArmEstimate> states;
      for (const auto& r : d.states) {
        auto e = to_estimate(r);
        e.t = sec(r.t_meas_ns);
        states.push_back(e);
      }
      io::write_states_csv(dir / "states.csv", states);
    }
  } catch (const io::FormatError& e) {
    throw StoreError(e.what());
  }
}

}  // namespace armtrack::store
