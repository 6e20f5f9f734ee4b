// A full disk and a read-only location give clear errors and leave the database consistent.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>
#include <armtrack/store/session_writer.hpp>

#include <cstring>

#include "fixtures.hpp"

namespace armtrack::store {
namespace {
using namespace testing;

// A small tmpfs at dir (root only); unmounted by the destructor.
struct SmallFs {
  std::filesystem::path dir;
  bool mounted = false;
  std::string why;
  SmallFs(const std::filesystem::path& d, const char* opts) : dir(d) {
    std::filesystem::create_directories(dir);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts) == 0;
    if (!mounted) why = std::strerror(errno);
  }
  bool remount_read_only() {
    return ::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
  ~SmallFs() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
};

TEST(StoreDiskErrors, full_disk_is_a_clear_error_and_database_stays_consistent) {
  TempDir tmp;
  SmallFs fs(tmp.path / "small", "size=1m");
  if (!fs.mounted) GTEST_SKIP() << "cannot mount a 1 MB tmpfs here (" << fs.why << "); needs root";
  const auto file = fs.dir / "s.db";
  std::uint64_t committed = 0;
  std::string error;
  {
    WriterOptions opt;
    opt.commit_interval = std::chrono::milliseconds(20);
    opt.overflow = OverflowPolicy::kBlock;
    SessionWriter w(file, opt);
    const auto key = w.open_session(meta("P03", "full"));
    for (std::uint64_t i = 0; i < 200000 && w.error().empty(); ++i) {
      w.append(key, imu(i));
      if (i % 1000 == 999) w.flush();
    }
    w.flush();
    error = w.error();
    committed = w.stats().committed;
    // A failing store still takes samples into its queue, to write them when there is room again
    // (this one never gets room: they are lost when the writer stops, and counted).
    EXPECT_TRUE(w.append(key, imu(999999)));
  }
  std::printf("error: %s\ncommitted before the disk filled: %llu samples\n", error.c_str(),
              static_cast<unsigned long long>(committed));
  ASSERT_FALSE(error.empty()) << "1 MB never filled";
  EXPECT_NE(error.find("full"), std::string::npos) << error;
  EXPECT_NE(error.find(file.string()), std::string::npos) << error;
  OpenOptions check;
  check.check = IntegrityCheck::kFull;
  Database db(file, check);  // integrity_check passes, or this throws
  const auto sessions = db.list_sessions();
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(db.imu(sessions[0].key).size(), committed);
}

TEST(StoreDiskErrors, read_only_location_is_a_clear_error) {
  TempDir tmp;
  std::filesystem::path dir = tmp.path / "ro";
  std::unique_ptr<SmallFs> fs;
  if (::geteuid() == 0) {
    // root ignores permission bits: a read-only mount is the only read-only place.
    fs = std::make_unique<SmallFs>(dir, "size=4m");
    if (!fs->mounted) GTEST_SKIP() << "cannot mount a tmpfs here (" << fs->why << ")";
  } else {
    std::filesystem::create_directories(dir);
  }
  const auto file = dir / "s.db";
  {
    SessionWriter w(file);
    const auto key = w.open_session(meta("P04", "ro"));
    for (std::uint64_t i = 0; i < 100; ++i) w.append(key, imu(i));
    w.close_session(key, kT0 + 100 * kImuPeriod);
  }
  if (fs)
    ASSERT_TRUE(fs->remount_read_only()) << std::strerror(errno);
  else
    ::chmod(dir.c_str(), 0555);
  try {
    SessionWriter w(file);
    FAIL() << "recorded into a read-only location";
  } catch (const StoreError& e) {
    std::printf("recorder: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("writable"), std::string::npos) << e.what();
  }
  try {
    Database db(dir / "new.db");
    FAIL() << "created a store in a read-only location";
  } catch (const StoreError& e) {
    std::printf("new store: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  if (!fs) ::chmod(dir.c_str(), 0755);
}

}  // namespace
}  // namespace armtrack::store
