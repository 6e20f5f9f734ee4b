#include <armtrack/portal/store_access.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

namespace armtrack::portal {
namespace fs = std::filesystem;

std::vector<std::string> export_formats() {
  // The store has no list of its formats; asking it about each name it might know keeps the portal
  // in step with it (MCAP is being added to the same export function by issue #18).
  std::vector<std::string> out;
  for (const char* name : {"csv", "trc", "mot", "c3d", "mcap", "folder"})
    if (store::parse_export_format(name)) out.emplace_back(name);
  return out;
}

std::string export_extension(const std::string& f) { return f == "folder" ? "tar" : f; }

std::string export_media_type(const std::string& f) {
  if (f == "csv") return "text/csv; charset=utf-8";
  if (f == "trc" || f == "mot") return "text/plain; charset=utf-8";
  if (f == "folder") return "application/x-tar";
  if (f == "mcap") return "application/x-mcap";
  return "application/octet-stream";
}

StoreAccess::StoreAccess(fs::path store, fs::path cache_dir, std::size_t cache_files)
    : store_(std::move(store)), cache_(std::move(cache_dir)), cache_files_(cache_files) {
  std::error_code ec;
  fs::create_directories(cache_, ec);
  if (ec)
    throw store::StoreError("cannot create the export cache folder " + cache_.string() + ": " + ec.message());
}

bool StoreAccess::exists() const { return fs::exists(store_); }

std::unique_ptr<store::Database> StoreAccess::take() {
  {
    std::lock_guard lock(m_);
    if (!idle_.empty()) {
      auto db = std::move(idle_.back());
      idle_.pop_back();
      return db;
    }
  }
  return std::make_unique<store::Database>(store_, store::OpenOptions::watcher());
}

void StoreAccess::give(std::unique_ptr<store::Database> db) {
  std::lock_guard lock(m_);
  if (idle_.size() < 8) idle_.push_back(std::move(db));
}

void StoreAccess::read(const std::function<void(const store::Database&)>& f) {
  auto db = take();
  f(*db);  // a connection that threw is dropped, not reused
  give(std::move(db));
}

void StoreAccess::write(const std::function<void(store::Database&)>& f) {
  store::OpenOptions o;
  o.create = false;
  o.check = store::IntegrityCheck::kNone;
  store::Database db(store_, o);
  f(db);
}

fs::path StoreAccess::export_file(store::SessionKey key, const std::string& track, const std::string& format,
                                  std::int64_t version) {
  const auto parsed = store::parse_export_format(format);
  if (!parsed) throw store::StoreError("the store cannot export '" + format + "'");
  const auto name = std::to_string(key) + "-" + std::to_string(version) + "-" +
                    (track.empty() ? "newest" : track) + "." + export_extension(format);
  const auto file = cache_ / name;
  std::lock_guard lock(export_m_);
  if (fs::exists(file)) return file;
  const auto tmp = cache_ / (name + ".part" + std::to_string(std::random_device{}()));
  std::error_code ec;
  // The store's own export call, as `armtrack sessions export` makes it (it loads what the format
  // needs: every stream for MCAP).
  if (*parsed == store::ExportFormat::kFolder) {
    const auto dir = tmp.string() + ".d";
    store::SessionData data;
    read([&](const store::Database& db) { data = store::export_session(db, key, *parsed, dir, track); });
    write_tar(dir, data.session.meta.patient_id + "-" + data.session.meta.session_id, tmp);
    fs::remove_all(dir, ec);
  } else {
    read([&](const store::Database& db) { store::export_session(db, key, *parsed, tmp, track); });
  }
  fs::rename(tmp, file, ec);
  if (ec) throw store::StoreError("cannot move the export into " + file.string() + ": " + ec.message());
  trim_cache();
  return file;
}

void StoreAccess::trim_cache() {
  std::vector<fs::directory_entry> files;
  for (const auto& e : fs::directory_iterator(cache_))
    if (e.is_regular_file()) files.push_back(e);
  if (files.size() <= cache_files_) return;
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.last_write_time() < b.last_write_time(); });
  std::error_code ec;
  for (std::size_t i = 0; i + cache_files_ < files.size(); ++i) fs::remove(files[i].path(), ec);
}

namespace {
// One 512-byte ustar header (POSIX.1-1988): name, mode, sizes in octal, checksum.
std::string tar_header(const std::string& name, std::uint64_t size, std::int64_t mtime) {
  std::string h(512, '\0');
  auto put = [&](std::size_t off, std::size_t len, const std::string& v) {
    std::memcpy(&h[off], v.data(), std::min(len, v.size()));
  };
  auto octal = [](std::uint64_t v, int width) {
    char b[24];
    std::snprintf(b, sizeof b, "%0*llo", width - 1, static_cast<unsigned long long>(v));
    return std::string(b);
  };
  put(0, 100, name);
  put(100, 8, octal(0644, 8));
  put(108, 8, octal(0, 8));
  put(116, 8, octal(0, 8));
  put(124, 12, octal(size, 12));
  put(136, 12, octal(static_cast<std::uint64_t>(mtime), 12));
  put(148, 8, std::string(8, ' '));
  h[156] = '0';
  put(257, 6, std::string("ustar\0", 6));
  put(263, 2, "00");
  unsigned sum = 0;
  for (unsigned char c : h) sum += c;
  put(148, 8, octal(sum, 7) + std::string(1, '\0'));
  return h;
}
}  // namespace

void write_tar(const fs::path& dir, const std::string& prefix, const fs::path& out) {
  std::ofstream o(out, std::ios::binary);
  if (!o) throw std::runtime_error("cannot write " + out.string());
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const auto size = fs::file_size(f);
    const auto name = prefix + "/" + f.filename().string();
    if (name.size() > 99) throw std::runtime_error("tar: file name too long: " + name);
    o << tar_header(name, size, std::time(nullptr));
    std::ifstream in(f, std::ios::binary);
    if (size > 0) o << in.rdbuf();
    o << std::string((512 - size % 512) % 512, '\0');
  }
  o << std::string(1024, '\0');
  if (!o) throw std::runtime_error("cannot write " + out.string());
}

}  // namespace armtrack::portal
