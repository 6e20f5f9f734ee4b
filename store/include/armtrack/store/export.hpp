#pragma once
// Exports of a stored session to the tools of biomechanics:
//  - folder: the interchange session folder (imu.csv, detections.csv, camera.yaml, subject.yaml,
//    states.csv) through armtrack_io's writers;
//  - csv: one file, one row per arm state (times, positions in m in the world frame, angles in deg);
//  - trc: OpenSim marker file (Shoulder, Elbow, Wrist) in mm, OpenSim axes: X forward (the subject's
//    facing direction), Y up, Z to the subject's right;
//  - mot: OpenSim motion file of joint angles in degrees (elv_angle, shoulder_elv, shoulder_rot,
//    elbow_flex_r / _l);
//  - c3d: C3D file (c3d.org user guide), Intel floats, markers SHOULDER, ELBOW, WRIST in mm in the
//    world frame (Z up) at the arm-state (IMU) rate;
//  - mcap: every stream of the session (IMU, detections, every arm-state track and its joint angles,
//    node health, session info) as one MCAP file (mcap.hpp) for Foxglove, Lichtblick, PlotJuggler.
// Times start at 0 at the session start. Every writer throws StoreError naming the file.
#include <armtrack/store/database.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace armtrack::store {

enum class ExportFormat { kFolder, kCsv, kTrc, kMot, kC3d, kMcap };
/// "folder", "csv", "trc", "mot", "c3d", "mcap"; nullopt otherwise.
std::optional<ExportFormat> parse_export_format(const std::string& name);

/// Everything an export needs of one session.
struct SessionData {
  SessionRow session;
  std::vector<ImuRecord> imu;
  std::vector<DetectionRecord> detections;
  std::vector<ArmStateRecord> states;  ///< of the chosen track
  std::string track;                   ///< its name ("" when the session has none)
  std::int64_t t0_ns = 0;              ///< time zero of the exports
  /// Only with `every_stream` (MCAP): the node health reports and every track with its states.
  std::vector<HealthRecord> health;
  struct Track {
    TrackRow row;
    std::vector<ArmStateRecord> states;
  };
  std::vector<Track> tracks;
};

/// Loads a session; `track` "" = the newest track (a re-fusion when there is one, else "live");
/// `every_stream` also loads the node health and all tracks (what an MCAP export holds).
SessionData load_session(const Database& db, SessionKey key, const std::string& track = "",
                         bool every_stream = false);

/// What salvage_session() could not read (rows on damaged pages, counted per table; a rowid
/// window's damaged rows are counted one by one).
struct SalvageReport {
  std::size_t unreadable_imu = 0, unreadable_detections = 0, unreadable_states = 0;
  bool tracks_unreadable = false;  ///< the arm-state tracks table itself is damaged: no states
  std::size_t total() const { return unreadable_imu + unreadable_detections + unreadable_states; }
};

/// load_session() for a damaged store (opened without its integrity check, see OpenOptions::watcher):
/// every row that can still be read, in time order; what cannot is counted into `report`.
SessionData salvage_session(const Database& db, SessionKey key, const std::string& track = "",
                            SalvageReport* report = nullptr);

void export_session(const SessionData& data, ExportFormat format, const std::filesystem::path& out);
/// Loads what `format` needs of a session and writes it: the one call behind `armtrack sessions
/// export` and the portal's downloads. Returns what was loaded (for the caller's message).
SessionData export_session(const Database& db, SessionKey key, ExportFormat format,
                           const std::filesystem::path& out, const std::string& track = "");

void export_folder(const SessionData& data, const std::filesystem::path& dir);
void export_csv(const SessionData& data, const std::filesystem::path& file);
void export_trc(const SessionData& data, const std::filesystem::path& file);
void export_mot(const SessionData& data, const std::filesystem::path& file);
void export_c3d(const SessionData& data, const std::filesystem::path& file);
/// Needs load_session(..., every_stream = true); see mcap.hpp.
void export_mcap(const SessionData& data, const std::filesystem::path& file);

/// World (z up) -> OpenSim (Y up, X forward, Z right) rotation rows for a subject facing forward_W.
std::array<Vec3, 3> opensim_axes(const Eigen::Vector3d& forward_W);

}  // namespace armtrack::store
