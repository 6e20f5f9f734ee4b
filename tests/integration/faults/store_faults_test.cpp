// Faults of the session store under a live recorder, as real processes:
//  - the disk fills during a session (a 4 MiB tmpfs, in this test's own mount namespace);
//  - the store becomes read-only during a session (every write of the recorder fails with EROFS,
//    injected by strace into its pwrite64 calls, then lifted);
//  - the store file is damaged (a page overwritten with garbage).
// Each checks what the recorder and `armtrack sessions` say, that nothing committed is lost and
// that SQLite's integrity check passes.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <sched.h>

#include <sqlite3.h>
#include <cerrno>
#include <cstring>
#include <random>
#include <set>

#include "fault_rig.hpp"

using namespace armtrack;
using namespace armtrack::faults;
using armtrack::testing::run_command;

namespace {

std::string patient_code(const char* what) { return std::string("FT") + what + std::to_string(::getpid()); }

/// The open session of `patient` once it has `rows` IMU rows on disk (or nullopt after 30 s).
std::optional<store::SessionRow> recording(const fs::path& db, const std::string& patient, std::size_t rows) {
  const auto end = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < end) {
    for (const auto& s : sessions(db))
      if (s.meta.patient_id == patient && imu_rows(db, s.key) >= rows) return s;
    std::this_thread::sleep_for(100ms);
  }
  return std::nullopt;
}

std::set<std::int64_t> imu_times(const fs::path& db, store::SessionKey key) {
  std::set<std::int64_t> t;
  store::Database d(db, store::OpenOptions::watcher());
  for (const auto& r : d.imu(key)) t.insert(r.t_meas_ns);
  return t;
}

/// Opens with SQLite's full integrity check (the constructor throws when it fails).
void expect_intact(const fs::path& db) {
  store::OpenOptions o;
  o.check = store::IntegrityCheck::kFull;
  o.read_only = true;
  o.create = false;
  EXPECT_NO_THROW(store::Database(db, o)) << "PRAGMA integrity_check failed on " << db;
}

/// A tmpfs of `size` at `dir`, in a mount namespace of this process's own (nothing leaks out).
struct SmallFilesystem {
  fs::path dir;
  std::string why_not;
  SmallFilesystem(const fs::path& d, const char* size) : dir(d) {
    fs::create_directories(dir);
    if (::unshare(CLONE_NEWNS) != 0)
      why_not = std::string("no mount namespace (unshare: ") + std::strerror(errno) + "; needs root)";
    else if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0)
      why_not = std::string("cannot make mounts private: ") + std::strerror(errno);
    else if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) != 0)
      why_not = std::string("cannot mount a tmpfs: ") + std::strerror(errno);
  }
  ~SmallFilesystem() {
    if (why_not.empty()) ::umount2(dir.c_str(), MNT_DETACH);
  }
  /// Writes a file until the filesystem is full; its size.
  std::size_t fill(const fs::path& file) const {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    std::vector<char> block(64 * 1024, 'x');
    std::size_t n = 0;
    while (f && std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0)
      n += block.size();
    if (f) std::fclose(f);
    return n;
  }
};

}  // namespace

TEST(StoreFaults, disk_full_during_a_session_is_said_kept_marked_incomplete_and_recording_goes_on) {
  TempDir dir("full");
  SmallFilesystem small(dir.path / "small", "4m");
  if (!small.why_not.empty()) GTEST_SKIP() << small.why_not;
  const auto sim = simulate(dir.path, 14);
  const auto db = small.dir / "sessions.db";
  int rc = -1;
  const std::string imported = run_command(
      exe("sessions") + " import " + sim.string() + " --db " + db.string() + " --patient EARLIER", &rc);
  ASSERT_EQ(rc, 0) << imported;
  const auto earlier = sessions(db).at(0);
  const std::size_t earlier_rows = imu_rows(db, earlier.key);

  const std::string patient = patient_code("full");
  RecordedSession rec(dir.path, sim, db, patient, {"--queue", "200", "--commit-ms", "50"});
  const auto open = recording(db, patient, 300);
  ASSERT_TRUE(open) << read_file(rec.recorder_log);
  const auto committed_before = imu_times(db, open->key);
  const std::size_t filler = small.fill(small.dir / "filler");
  std::printf("disk filled (%zu KiB of filler) with %zu IMU samples committed\n", filler / 1024,
              committed_before.size());
  EXPECT_TRUE(log_says(rec.recorder_log, "the disk is full", 10s)) << read_file(rec.recorder_log);
  std::this_thread::sleep_for(3s);  // longer than the 200-sample queue holds at ~130 samples/s
  fs::remove(small.dir / "filler");
  EXPECT_TRUE(log_says(rec.recorder_log, "can be written again", 10s)) << read_file(rec.recorder_log);
  ASSERT_TRUE(rec.finish()) << read_file(rec.recorder_log);
  const std::string log = read_file(rec.recorder_log);
  std::printf("recorder's log:\n%s", log.c_str());

  expect_intact(db);
  const auto closed = wait_closed(db, patient, 5s);
  ASSERT_TRUE(closed);
  EXPECT_EQ(closed->status, store::SessionStatus::kIncomplete)
      << "samples were dropped while the disk was full";
  const auto after = imu_times(db, closed->key);
  for (const auto t : committed_before)
    ASSERT_TRUE(after.count(t)) << "a committed IMU sample is gone: " << t;
  EXPECT_GT(after.size(), committed_before.size() + 200) << "recording did not go on after the disk had room";
  // The last second before the session closed: every sample there (written after the recovery).
  const auto rows = store::Database(db, store::OpenOptions::watcher()).imu(closed->key);
  ASSERT_FALSE(rows.empty());
  const auto last = rows.back().t_meas_ns;
  std::size_t last_second = 0;
  for (const auto& r : rows) last_second += r.t_meas_ns > last - 1'000'000'000 ? 1 : 0;
  EXPECT_GE(last_second, 99u) << "samples lost after the recovery";
  EXPECT_EQ(imu_rows(db, earlier.key), earlier_rows) << "the earlier session changed";
  std::printf("stored %zu IMU samples (%zu before the disk filled); earlier session intact, %zu samples\n",
              after.size(), committed_before.size(), earlier_rows);
}

TEST(StoreFaults, store_made_read_only_while_recording_is_said_and_recording_goes_on_when_writable) {
  if (!fs::exists("/usr/bin/strace")) GTEST_SKIP() << "strace (the fault injector) is not installed";
  TempDir dir("ro");
  const auto sim = simulate(dir.path, 10);
  const auto db = dir.path / "sessions.db";
  const std::string patient = patient_code("ro");
  RecordedSession rec(dir.path, sim, db, patient, {"--commit-ms", "50"});
  const auto open = recording(db, patient, 200);
  ASSERT_TRUE(open) << read_file(rec.recorder_log);
  const auto committed_before = imu_times(db, open->key);
  // From now on every pwrite64 of the recorder (its database and WAL writes) fails as on a
  // read-only filesystem; detaching strace makes the store writable again.
  Process strace({"/usr/bin/strace", "-qq", "-f", "-o", "/dev/null", "-e", "trace=pwrite64", "-e",
                  "inject=pwrite64:error=EROFS", "-p", std::to_string(rec.recorder->pid())});
  // SQLite calls it a disk I/O error; the recorder says it cannot write, and what happens meanwhile.
  const bool said = log_says(rec.recorder_log, "cannot write the sessions into", 10s);
  if (!said && strace.wait(0ms) != -1) GTEST_SKIP() << "strace cannot attach here (no ptrace)";
  EXPECT_TRUE(said) << read_file(rec.recorder_log);
  std::this_thread::sleep_for(2s);
  strace.signal(SIGINT);
  strace.wait(10s);
  EXPECT_TRUE(log_says(rec.recorder_log, "can be written again", 10s)) << read_file(rec.recorder_log);
  ASSERT_TRUE(rec.finish()) << read_file(rec.recorder_log);
  std::printf("recorder's log:\n%s", read_file(rec.recorder_log).c_str());

  expect_intact(db);
  const auto closed = wait_closed(db, patient, 5s);
  ASSERT_TRUE(closed);
  // The default queue held everything meanwhile: nothing lost, the session is complete.
  EXPECT_EQ(closed->status, store::SessionStatus::kComplete);
  const auto after = imu_times(db, closed->key);
  for (const auto t : committed_before)
    ASSERT_TRUE(after.count(t)) << "a committed IMU sample is gone: " << t;
  const std::string fed = read_file(dir.path / "imu-feed.log");
  unsigned long long published = 0;
  ASSERT_EQ(std::sscanf(fed.substr(fed.find("armtrack-live-feed: ")).c_str(), "armtrack-live-feed: %llu",
                        &published),
            1)
      << fed;
  EXPECT_EQ(after.size(), published) << "IMU samples published vs stored";
}

namespace {

/// The middle leaf page of TABLE (SQLite's dbstat), 1-based; 0 if there is none. A page chosen by the
/// file's size alone may hold an index or another table's rows as the schema grows.
long middle_leaf_page(const fs::path& db, const char* table) {
  sqlite3* h = nullptr;
  std::vector<long> pages;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    const char* sql = "SELECT pageno FROM dbstat WHERE name = ?1 AND pagetype = 'leaf' ORDER BY pageno";
    if (sqlite3_prepare_v2(h, sql, -1, &st, nullptr) == SQLITE_OK) {
      sqlite3_bind_text(st, 1, table, -1, SQLITE_STATIC);
      while (sqlite3_step(st) == SQLITE_ROW) pages.push_back(sqlite3_column_int64(st, 0));
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return pages.empty() ? 0 : pages[pages.size() / 2];
}

}  // namespace

TEST(StoreFaults, damaged_store_is_said_in_plain_words_and_export_recovers_what_is_readable) {
  TempDir dir("damaged");
  const auto sim = simulate(dir.path, 30);
  const auto db = dir.path / "sessions.db";
  int rc = -1;
  for (const char* p : {"A", "B"})
    ASSERT_EQ(
        (run_command(exe("sessions") + " import " + sim.string() + " --db " + db.string() + " --patient " + p,
                     &rc),
         rc),
        0);
  const std::size_t rows_each = io::read_imu_csv(sim / "imu.csv").size();
  {
    // A page in the middle of the file overwritten with garbage (the same garbage every run).
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    const auto page = middle_leaf_page(db, "imu_samples");
    ASSERT_GT(page, 0) << "no leaf page of imu_samples in " << db;
    std::mt19937 rng(19);
    std::vector<char> garbage(4096);
    for (auto& c : garbage) c = static_cast<char>(rng());
    f.seekp(static_cast<std::streamoff>((page - 1) * 4096));
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const std::string list = run_command(exe("sessions") + " list --db " + db.string(), &rc);
  std::printf("sessions list:\n%s", list.c_str());
  EXPECT_EQ(rc, 0) << "list shows what can be read";
  EXPECT_NE(list.find("is damaged"), std::string::npos) << list;
  EXPECT_NE(list.find("2 session(s)"), std::string::npos) << list;

  const std::string recorder =
      run_command("timeout 20 " + exe("recorder") + " --all --db " + db.string(), &rc);
  std::printf("recorder:\n%s", recorder.c_str());
  EXPECT_EQ(rc, 1) << "the recorder refuses a damaged store, with an error (not a crash)";
  EXPECT_NE(recorder.find("is damaged"), std::string::npos) << recorder;

  std::size_t exported = 0;
  for (const char* key : {"1", "2"}) {
    const auto out = dir.path / (std::string("export-") + key);
    const std::string said = run_command(
        exe("sessions") + " export " + key + " --db " + db.string() + " --format folder -o " + out.string(),
        &rc);
    std::printf("export %s:\n%s", key, said.c_str());
    ASSERT_EQ(rc, 0) << said;
    EXPECT_NE(said.find("exporting what could be read"), std::string::npos) << said;
    const auto imu = io::read_imu_csv(out / "imu.csv");  // and it reads back: times increasing, all finite
    EXPECT_LE(imu.size(), rows_each);
    exported += imu.size() + io::read_detections_csv(out / "detections.csv").size();
  }
  const std::size_t all = 2 * (rows_each + io::read_detections_csv(sim / "detections.csv").size());
  std::printf("exported %zu of %zu samples from the damaged store\n", exported, all);
  EXPECT_GT(exported, all * 9 / 10) << "one damaged page must not take more than a page's rows";
  EXPECT_LT(exported, all) << "the damaged page held samples: some must be missing";
}
