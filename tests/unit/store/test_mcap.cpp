// The MCAP export read back: by the store's own reader here (rows identical after a round trip,
// damaged files refused with the offset); by @mcap/core, the reference reader, in tests/node.
#include <gtest/gtest.h>
#include <armtrack/store/mcap.hpp>
#include <armtrack/store/session_writer.hpp>

#include <cstring>
#include <fstream>

#include "fixtures.hpp"

namespace armtrack::store {
namespace {
using namespace testing;

class StoreMcap : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_.path / "s.db";
    {
      SessionWriter w(file_);
      const auto key = w.open_session(meta("P07", "20251212T000000Z-0007"));
      for (std::uint64_t i = 0; i < kN; ++i) {
        w.append(key, imu(i));
        w.append(key, arm_state(i));
        if (i % 4 == 0) w.append(key, detection(i / 4));
        if (i % 100 == 0) {
          HealthRecord h;
          h.node = "fusion";
          h.topic = "armtrack/arm_state";
          h.t_ns = kT0 + static_cast<std::int64_t>(i) * kImuPeriod;
          h.t_recv_ns = h.t_ns + 1000;
          h.rate_hz = 99.5;
          h.samples = i;
          h.status = "fusing";
          w.append(key, h);
        }
      }
      w.close_session(key, kT0 + kN * kImuPeriod);
      w.flush();
    }
    Database db(file_);
    key_ = db.list_sessions().at(0).key;
    std::vector<ArmStateRecord> smoothed;
    for (std::uint64_t i = 0; i < kN; i += 2) {
      smoothed.push_back(arm_state(i));
      smoothed.back().cov_elbow_W[4] = 1e-4 * static_cast<double>(i);
    }
    db.add_track(key_, "smoothed", "ekf-lm+smooth", "--smooth", smoothed);
  }
  static constexpr std::uint64_t kN = 2000;
  TempDir dir_;
  std::filesystem::path file_;
  SessionKey key_ = 0;
};

// Field by field (the structs hold padding, so no memcmp of whole records).
bool equal(const ArmStateRecord& a, const ArmStateRecord& b) {
  return a.sequence_number == b.sequence_number && a.t_meas_ns == b.t_meas_ns && a.t_recv_ns == b.t_recv_ns &&
         a.t_input_source_ns == b.t_input_source_ns && a.p_wrist_W == b.p_wrist_W &&
         a.p_elbow_W == b.p_elbow_W && a.p_shoulder_W == b.p_shoulder_W && a.v_wrist_W == b.v_wrist_W &&
         a.cov_wrist_W == b.cov_wrist_W && a.elbow_flexion_deg == b.elbow_flexion_deg &&
         a.shoulder_elevation_deg == b.shoulder_elevation_deg &&
         a.shoulder_plane_deg == b.shoulder_plane_deg && a.shoulder_rotation_deg == b.shoulder_rotation_deg &&
         a.method == b.method && a.flags == b.flags && a.constraint_residual_m == b.constraint_residual_m &&
         a.cov_elbow_W == b.cov_elbow_W;
}
bool equal(const ImuRecord& a, const ImuRecord& b) {
  return a.sensor_id == b.sensor_id && a.sequence_number == b.sequence_number && a.t_meas_ns == b.t_meas_ns &&
         a.t_recv_ns == b.t_recv_ns && a.q_W_B == b.q_W_B && a.f_B == b.f_B && a.omega_B == b.omega_B &&
         a.m_B == b.m_B && a.has_magnetometer == b.has_magnetometer && a.flags == b.flags;
}
bool equal(const DetectionRecord& a, const DetectionRecord& b) {
  return a.camera_id == b.camera_id && a.frame_number == b.frame_number &&
         a.t_exposure_ns == b.t_exposure_ns && a.t_recv_ns == b.t_recv_ns && a.state == b.state &&
         a.u_px == b.u_px && a.v_px == b.v_px && a.confidence == b.confidence &&
         a.exposure_duration_ns == b.exposure_duration_ns;
}
bool equal(const HealthRecord& a, const HealthRecord& b) {
  return a.node == b.node && a.topic == b.topic && a.t_ns == b.t_ns && a.t_recv_ns == b.t_recv_ns &&
         a.rate_hz == b.rate_hz && a.samples == b.samples && a.status == b.status;
}
template <class R>
::testing::AssertionResult all_equal(const std::vector<R>& a, const std::vector<R>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << a.size() << " vs " << b.size() << " rows";
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!equal(a[i], b[i])) return ::testing::AssertionFailure() << "row " << i << " differs";
  return ::testing::AssertionSuccess();
}

TEST_F(StoreMcap, round_trip_gives_identical_rows_of_every_stream_and_track) {
  const auto mcap = dir_.path / "s.mcap";
  Database db(file_);
  const auto data = export_session(db, key_, ExportFormat::kMcap, mcap);
  ASSERT_EQ(data.tracks.size(), 2u);
  Database other(dir_.path / "other.db");
  const auto r = import_mcap(other, mcap);
  EXPECT_EQ(r.tracks, 2u);
  EXPECT_EQ(r.states, kN + kN / 2);
  const auto a = db.session(key_), b = other.session(r.key);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->meta.patient_id, "P07");
  EXPECT_EQ(b->meta.session_id, a->meta.session_id);
  EXPECT_EQ(b->meta.t_end_ns, a->meta.t_end_ns);
  EXPECT_EQ(b->status, a->status);
  EXPECT_EQ(b->recorder_version, a->recorder_version);
  EXPECT_EQ(b->t_last_sample_ns, a->t_last_sample_ns);
  EXPECT_EQ(b->meta.camera.K, a->meta.camera.K);
  EXPECT_EQ(b->meta.camera.t_cw, a->meta.camera.t_cw);
  EXPECT_EQ(b->meta.subject.p_shoulder_W, a->meta.subject.p_shoulder_W);
  EXPECT_EQ(b->meta.pattern, a->meta.pattern);
  EXPECT_TRUE(all_equal(db.imu(key_), other.imu(r.key)));
  EXPECT_TRUE(all_equal(db.detections(key_), other.detections(r.key)));
  EXPECT_TRUE(all_equal(db.health(key_), other.health(r.key)));
  for (const auto& t : db.tracks(key_)) {
    const auto u = other.track(r.key, t.name);
    ASSERT_TRUE(u) << t.name;
    EXPECT_EQ(u->method, t.method);
    EXPECT_EQ(u->settings, t.settings);
    EXPECT_EQ(u->created_ns, t.created_ns);
    EXPECT_TRUE(all_equal(db.arm_states(t.id), other.arm_states(u->id))) << t.name;
  }
  // The same session again is refused, naming where it already is.
  try {
    import_mcap(other, mcap);
    FAIL() << "imported twice";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("already in"), std::string::npos) << e.what();
  }
}

TEST_F(StoreMcap, damaged_files_are_refused_with_what_and_where) {
  const auto mcap = dir_.path / "s.mcap";
  Database db(file_);
  export_session(db, key_, ExportFormat::kMcap, mcap);
  std::string bytes;
  {
    std::ifstream in(mcap, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir_.path / name, std::ios::binary) << b;
    return dir_.path / name;
  };
  auto message = [&](const std::filesystem::path& f) {
    Database other(dir_.path / ("x" + f.filename().string() + ".db"));
    try {
      import_mcap(other, f);
    } catch (const StoreError& e) {
      EXPECT_TRUE(other.list_sessions().empty());  // nothing half-imported
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(write("text.mcap", "hello, not mcap at all")).find("not an MCAP file"),
            std::string::npos);
  EXPECT_NE(message(write("cut.mcap", bytes.substr(0, bytes.size() / 2))).find("truncated"),
            std::string::npos);
  // A flipped byte inside the first chunk's compressed records: zstd or the chunk CRC says so.
  std::size_t chunk = 8;  // after the magic: walk the records (opcode u8, length u64) to the first Chunk
  while (bytes[chunk] != '\x06') {
    std::uint64_t length = 0;
    std::memcpy(&length, bytes.data() + chunk + 1, 8);
    chunk += 9 + length;
  }
  std::string flipped = bytes;
  flipped[chunk + 200] = static_cast<char>(flipped[chunk + 200] ^ 0x5a);
  const auto m = message(write("flip.mcap", flipped));
  EXPECT_NE(m.find("byte "), std::string::npos) << m;
  EXPECT_NE(m.find("expected"), std::string::npos) << m;
  // A chunk declaring 32 TiB of records (found by the fuzzer: it was allocated before any check) is
  // refused before anything is allocated, and says where.
  std::string huge = bytes;
  const std::uint64_t declared = std::uint64_t{1} << 45;
  std::memcpy(huge.data() + chunk + 9 + 16, &declared, 8);  // opcode, length, start and end times
  const auto h = message(write("huge.mcap", huge));
  EXPECT_NE(h.find("at most 256 MiB uncompressed"), std::string::npos) << h;
  EXPECT_NE(h.find("byte "), std::string::npos) << h;
}

}  // namespace
}  // namespace armtrack::store
