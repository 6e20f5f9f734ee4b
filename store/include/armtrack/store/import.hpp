#pragma once
// `armtrack sessions import DIR`: an offline session folder (imu.csv, detections.csv, camera.yaml,
// subject.yaml, optional states.csv) into the store as one finished session, times shifted so that
// t = 0 is the session start. Simulated or externally recorded sessions can then be listed,
// reported and exported like recorded ones.
#include <armtrack/store/database.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace armtrack::store {

struct ImportOptions {
  std::string patient_id = "imported";  ///< the session's patient code
  std::string pattern;                  ///< free text stored with the session ("" = none)
  std::int64_t t0_ns = 0;               ///< session start, ns since the Unix epoch (0 = now)
  std::string software_version;         ///< stored with the session
};

struct ImportResult {
  SessionKey key = 0;
  std::string session_id;  ///< FOLDERNAME-MILLISECONDS
  std::size_t imu = 0, detections = 0, states = 0;
};

/// Reads the folder (io::FormatError naming FILE:LINE:COLUMN when a file is bad: nothing is stored
/// then) and writes it into the store at `db` (StoreError when that fails).
ImportResult import_session_folder(const std::filesystem::path& db, const std::filesystem::path& dir,
                                   const ImportOptions& options = {});

}  // namespace armtrack::store
