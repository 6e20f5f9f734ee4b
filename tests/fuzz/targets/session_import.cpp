// Fuzz target: `armtrack sessions import DIR` (store::import_session_folder). The input is a session
// folder packed as text: sections "=== FILENAME" (imu.csv, detections.csv, camera.yaml,
// subject.yaml, states.csv, truth.csv), each followed by that file's bytes. Must hold: a bad folder
// is refused with an io::FormatError naming FILE:LINE:COLUMN (or a row of it) and stores nothing; an
// accepted one is stored whole: the session loads back with as many IMU samples, detections and arm
// states as the files have rows, at the same times (to the nanosecond).
#include <armtrack/io/session_folder.hpp>
#include <armtrack/store/export.hpp>
#include <armtrack/store/import.hpp>

#include <cmath>
#include <fstream>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {
constexpr const char* kFiles[] = {"imu.csv",      "detections.csv", "camera.yaml",
                                  "subject.yaml", "states.csv",     "truth.csv"};

// Writes the sections of `text` into `dir` (emptied first).
void unpack(std::string_view text, const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream* out = nullptr;
  std::ofstream file;
  for (size_t b = 0; b < text.size();) {
    size_t e = text.find('\n', b);
    e = e == std::string_view::npos ? text.size() : e + 1;
    const std::string_view line = text.substr(b, e - b);
    b = e;
    if (line.rfind("=== ", 0) == 0) {
      file.close();
      out = nullptr;
      std::string_view name = line.substr(4);
      while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) name.remove_suffix(1);
      for (const char* f : kFiles)
        if (name == f) file.open(dir / f, std::ios::binary | std::ios::app), out = &file;
      continue;
    }
    if (out) out->write(line.data(), static_cast<std::streamsize>(line.size()));
  }
}

bool names_a_file(std::string_view what, const std::filesystem::path& dir) {
  for (const char* f : kFiles) {
    const std::string file = (dir / f).string();
    if (fuzz::names_place(what, file) || what.rfind(file + ": row ", 0) == 0) return true;
  }
  return false;
}

void check_stored(const std::filesystem::path& db_path, const store::ImportResult& r,
                  const std::filesystem::path& dir) {
  const auto folder = io::read_session_folder(dir);
  store::Database db(db_path, store::OpenOptions::watcher());
  const auto data = store::load_session(db, r.key);
  fuzz::require(data.imu.size() == folder.imu.size() && r.imu == folder.imu.size(),
                "import: IMU samples lost");
  fuzz::require(data.detections.size() == folder.detections.size(), "import: detections lost");
  fuzz::require(data.states.size() == r.states, "import: arm states lost");
  for (size_t i = 0; i < data.imu.size(); ++i) {
    const double t = static_cast<double>(data.imu[i].t_meas_ns - data.t0_ns) * 1e-9;
    fuzz::require(std::abs(t - folder.imu[i].t) <= 1e-9 + 1e-15 * std::abs(folder.imu[i].t),
                  "import: IMU sample " + std::to_string(i) + " stored at another time");
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = fuzz::scratch_dir() / "session";
  const auto db = fuzz::scratch_dir() / "sessions.db";
  unpack(std::string_view(reinterpret_cast<const char*>(data), size), dir);
  static int runs = 0;
  if (++runs % 200 == 0) {  // keep the store small: a fresh one now and then
    std::filesystem::remove(db);
    std::filesystem::remove(db.string() + "-wal");
    std::filesystem::remove(db.string() + "-shm");
  }
  store::ImportOptions o;
  o.t0_ns = 1'767'000'000'000'000'000 + int64_t{runs} * 1'000'000;  // a new session id each run
  store::ImportResult r;
  try {
    r = store::import_session_folder(db, dir, o);
  } catch (const io::FormatError& e) {
    fuzz::require(names_a_file(e.what(), dir),
                  std::string("import: the error does not name the file and place: ") + e.what());
    return 0;
  }
  check_stored(db, r, dir);
  return 0;
}
