#pragma once
// The portal's way into the recorder's session store: one connection per thread (a store Database
// is not thread-safe), session data in time windows for the replay, and the export files, made with
// the store's own export function (as `armtrack sessions export` does) and kept in a cache folder
// so that range requests for one download do not export again.
#include <armtrack/store/database.hpp>
#include <armtrack/store/export.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace armtrack::portal {

/// The export formats the store offers, by the name parse_export_format() takes ("folder" is
/// served as a tar archive). Asked of the store at run time, so a format it adds (MCAP) appears.
std::vector<std::string> export_formats();
/// The file name extension and media type of an export format's download.
std::string export_extension(const std::string& format);
std::string export_media_type(const std::string& format);

class StoreAccess {
 public:
  /// `store` the recorder's store file; `cache_dir` where export files are kept (created).
  StoreAccess(std::filesystem::path store, std::filesystem::path cache_dir, std::size_t cache_files = 50);

  const std::filesystem::path& path() const { return store_; }
  bool exists() const;

  /// Runs `f` with a read-only connection that this call has to itself.
  void read(const std::function<void(const store::Database&)>& f);
  /// Runs `f` with a writing connection (the sync's re-fusions).
  void write(const std::function<void(store::Database&)>& f);

  /// The export of session `key` (track `track`) as `format`, made now or taken from the cache.
  /// `version` tells a changed session apart (its last sample time). Throws StoreError.
  std::filesystem::path export_file(store::SessionKey key, const std::string& track,
                                    const std::string& format, std::int64_t version);

 private:
  std::unique_ptr<store::Database> take();
  void give(std::unique_ptr<store::Database> db);
  void trim_cache();

  std::filesystem::path store_;
  std::filesystem::path cache_;
  std::size_t cache_files_;
  std::mutex m_;
  std::vector<std::unique_ptr<store::Database>> idle_;
  std::mutex export_m_;  // one export at a time (each loads a whole session)
};

/// Writes a ustar archive of the files of `dir` (one level) to `out`; names inside are
/// `prefix/NAME`. Throws std::runtime_error naming the file.
void write_tar(const std::filesystem::path& dir, const std::string& prefix, const std::filesystem::path& out);

}  // namespace armtrack::portal
