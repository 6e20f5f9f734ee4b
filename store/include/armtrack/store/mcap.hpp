#pragma once
// A session as an MCAP file (mcap.dev), the container Foxglove, Lichtblick and PlotJuggler open and
// ROS 2 records by default.
//
// Channels, one schema each (encoding omgidl: the text of idl/armtrack.idl, so that a viewer decodes
// the same types the DDS bus carries; messages CDR, little-endian XCDR1 as on the bus):
//   armtrack/session_info          SessionInfo: at the start (OPEN) and, once ended, at the end (CLOSED)
//   armtrack/imu                   ImuSample
//   armtrack/detection             Detection
//   armtrack/arm_state/TRACK       ArmState, one channel per stored track (live, lagged, smoothed,
//                                  refusion-N); metadata: track, method, settings, created_ns
//   armtrack/joint_angles/TRACK    JointAngles of that track, for plotting alone
//   armtrack/node_health           NodeHealth
// Log time = the measurement time (t_meas_ns, t_exposure_ns, NodeHealth t_ns) in ns since the Unix
// epoch; publish time = when the recorder received the sample (the store's t_recv_ns; the log time for
// joint angles, which the export derives). The Metadata
// record "armtrack.session" holds what the store adds (status, recorder_version, t_last_sample_ns).
//
// The file is chunked (zstd, about 1 MiB of messages a chunk, in log-time order) with message
// indexes, chunk indexes, statistics and summary offsets, so that a reader can fetch only the part it
// shows (over HTTP range requests too). Why omgidl + CDR rather than JSON: the same bytes as the bus,
// one schema file we already keep, and a smaller file (JSON prints every double as up to 17
// digits: about 1.4 times larger compressed on a 10-minute session; armtrack-bench-mcap).
#include <armtrack/store/export.hpp>

#include <filesystem>

namespace armtrack::store {

/// How export_mcap compresses (the defaults are what `sessions export` uses).
struct McapOptions {
  std::size_t chunk_size = 1 << 20;  ///< uncompressed bytes of messages per chunk (a range read's unit)
  int zstd_level = 3;                ///< 1..19; 0 = chunks not compressed
};

/// export_mcap (export.hpp) with other compression settings.
void export_mcap(const SessionData& data, const std::filesystem::path& file, const McapOptions& options);

struct McapImport {
  SessionKey key = 0;  ///< the new session's key
  SessionRow session;
  std::size_t imu = 0, detections = 0, health = 0, tracks = 0, states = 0;
};

/// Reads an MCAP file written by export_mcap (or by any writer using the same topics and types) into
/// `db` as a new session: the same rows as the exported session. StoreError naming the file and the
/// byte offset when it is not MCAP or not armtrack's, or when `db` already holds that patient's
/// session of the same id (with its key).
McapImport import_mcap(Database& db, const std::filesystem::path& file);

}  // namespace armtrack::store
