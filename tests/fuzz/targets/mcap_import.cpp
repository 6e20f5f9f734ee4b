// Fuzz target: `armtrack sessions import FILE.mcap` (store::import_mcap): any bytes as an MCAP file.
// Must hold: a refusal is a StoreError naming the file (and the byte offset where it can); an
// accepted file is a new session that exports back to MCAP (export_mcap) and imports again into a
// fresh store with the same rows.
#include <armtrack/store/mcap.hpp>

#include <string>

#include "../fuzz_support.hpp"

using namespace armtrack;

namespace {
void fresh(const std::filesystem::path& db) {
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + ext);
}

store::McapImport import(const std::filesystem::path& db_path, const std::filesystem::path& file) {
  store::Database db(db_path);
  return store::import_mcap(db, file);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = fuzz::write_scratch("session.mcap", data, size);
  const auto db = fuzz::scratch_dir() / "mcap.db";
  fresh(db);
  store::McapImport first;
  try {
    first = import(db, file);
  } catch (const store::StoreError& e) {
    const std::string what = e.what();
    fuzz::require(what.find(file.string()) != std::string::npos,
                  "import_mcap: the error does not name the file: " + what);
    return 0;
  }
  // Accepted: export it again and import that into a fresh store.
  const auto again = fuzz::scratch_dir() / "again.mcap";
  {
    store::Database d(db, store::OpenOptions::watcher());
    store::export_session(d, first.key, store::ExportFormat::kMcap, again, "");
  }
  fresh(db);
  store::McapImport second;
  try {
    second = import(db, again);
  } catch (const store::StoreError& e) {
    fuzz::fail(std::string("import_mcap: what export_mcap wrote does not import back: ") + e.what());
  }
  fuzz::require(second.imu == first.imu && second.detections == first.detections &&
                    second.health == first.health && second.tracks == first.tracks &&
                    second.states == first.states,
                "import_mcap: the session changed on export and import");
  return 0;
}
