// Exports read back by readers written from the formats' specifications (spec_readers.hpp).
#include <gtest/gtest.h>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/store/export.hpp>
#include <armtrack/store/session_writer.hpp>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "spec_readers.hpp"

namespace armtrack::store {
namespace {
using namespace testing;

class StoreExport : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_.path / "s.db";
    SessionWriter w(file_);
    auto m = meta("P07", "20251212T000000Z-0007");
    m.subject.forward_W = Eigen::Vector3d(0.0, -1.0, 0.0);  // facing the camera (-y)
    const auto key = w.open_session(m);
    for (std::uint64_t i = 0; i < kN; ++i) {
      w.append(key, imu(i));
      w.append(key, arm_state(i));
      if (i % 4 == 0) w.append(key, detection(i / 4));
    }
    w.close_session(key, kT0 + kN * kImuPeriod);
    w.flush();
    Database db(file_);
    data_ = load_session(db, db.list_sessions().at(0).key);
  }
  static constexpr std::uint64_t kN = 500;
  TempDir dir_;
  std::filesystem::path file_;
  SessionData data_;
};

TEST_F(StoreExport, c3d_follows_the_specification_and_keeps_marker_positions) {
  const auto out = dir_.path / "s.c3d";
  export_c3d(data_, out);
  EXPECT_EQ(std::filesystem::file_size(out) % 512, 0u);
  const auto c = read_c3d(out.string());
  EXPECT_EQ(c.processor, 84);
  EXPECT_EQ(c.header_points, 3);
  EXPECT_EQ(c.header_first, 1);
  EXPECT_EQ(c.header_last, static_cast<int>(kN));
  EXPECT_LT(c.header_scale, 0.0f);
  EXPECT_EQ(c.header_data_start, c.params.at("POINT:DATA_START").i16());
  EXPECT_NEAR(c.params.at("POINT:RATE").f32(), 100.0f, 1e-3);
  EXPECT_NEAR(c.header_rate, 100.0f, 1e-3);
  EXPECT_EQ(c.params.at("POINT:UNITS").strings().at(0), "mm");
  ASSERT_EQ(c.labels, (std::vector<std::string>{"SHOULDER", "ELBOW", "WRIST"}));
  ASSERT_EQ(c.frames.size(), kN);
  for (std::size_t f = 0; f < kN; f += 37) {
    const auto ref = arm_state(f);
    const Vec3* pts[3] = {&ref.p_shoulder_W, &ref.p_elbow_W, &ref.p_wrist_W};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(c.frames[f][static_cast<std::size_t>(k)][static_cast<std::size_t>(a)],
                    1000.0 * (*pts[k])[static_cast<std::size_t>(a)], 1e-3)
            << "frame " << f << " marker " << k;
    EXPECT_GE(c.frames[f][2][3], 0.0f);  // valid point
  }
}

TEST_F(StoreExport, trc_uses_opensim_axes_in_mm_and_keeps_marker_positions) {
  const auto out = dir_.path / "s.trc";
  export_trc(data_, out);
  const auto t = read_trc(out.string());
  EXPECT_EQ(t.header.at("Units"), "mm");
  EXPECT_EQ(std::stoi(t.header.at("NumMarkers")), 3);
  EXPECT_EQ(std::stoul(t.header.at("NumFrames")), kN);
  EXPECT_NEAR(std::stod(t.header.at("DataRate")), 100.0, 1e-3);
  ASSERT_EQ(t.columns, (std::vector<std::string>{"Shoulder", "Elbow", "Wrist"}));
  ASSERT_EQ(t.rows.size(), kN);
  // OpenSim: Y up; X forward = (0,-1,0) in the world; Z = X x Y = the subject's right = (-1,0,0).
  for (std::size_t f = 0; f < kN; f += 41) {
    const auto ref = arm_state(f);
    const auto& row = t.rows[f];
    EXPECT_EQ(row[0], static_cast<double>(f + 1));
    EXPECT_NEAR(row[1], static_cast<double>(f) * 0.01, 1e-6);
    const Vec3* pts[3] = {&ref.p_shoulder_W, &ref.p_elbow_W, &ref.p_wrist_W};
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(row[2 + 3 * k + 0], -1000.0 * (*pts[k])[1], 1e-4);
      EXPECT_NEAR(row[2 + 3 * k + 1], 1000.0 * (*pts[k])[2], 1e-4);
      EXPECT_NEAR(row[2 + 3 * k + 2], -1000.0 * (*pts[k])[0], 1e-4);
    }
  }
}

TEST_F(StoreExport, mot_holds_joint_angles_in_degrees) {
  const auto out = dir_.path / "s.mot";
  export_mot(data_, out);
  const auto t = read_mot(out.string());
  EXPECT_EQ(t.header.at("inDegrees"), "yes");
  EXPECT_EQ(std::stoul(t.header.at("nRows")), kN);
  EXPECT_EQ(std::stoul(t.header.at("nColumns")), t.columns.size());
  ASSERT_EQ(t.columns,
            (std::vector<std::string>{"time", "elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flex_r"}));
  ASSERT_EQ(t.rows.size(), kN);
  for (std::size_t f = 0; f < kN; f += 29) {
    const auto ref = arm_state(f);
    EXPECT_NEAR(t.rows[f][1], ref.shoulder_plane_deg, 1e-4);
    EXPECT_NEAR(t.rows[f][2], ref.shoulder_elevation_deg, 1e-4);
    EXPECT_NEAR(t.rows[f][4], ref.elbow_flexion_deg, 1e-4);
  }
}

TEST_F(StoreExport, folder_is_read_back_by_the_interchange_reader) {
  const auto out = dir_.path / "folder";
  export_folder(data_, out);
  const auto f = io::read_session_folder(out);
  ASSERT_EQ(f.imu.size(), kN);
  EXPECT_NEAR(f.imu[10].t, 0.10, 1e-9);
  EXPECT_NEAR(f.imu[10].f_B.x(), imu(10).f_B[0], 1e-9);
  ASSERT_EQ(f.detections.size(), kN / 4);
  EXPECT_FALSE(f.detections[49].uv_px.has_value());  // occluded frame
  EXPECT_NEAR(f.detections[10].uv_px->x(), detection(10).u_px, 1e-6);
  EXPECT_NEAR(f.camera.K(0, 0), 600.0, 1e-12);
  const auto states = io::read_states_csv(out / "states.csv");
  ASSERT_EQ(states.size(), kN);
  EXPECT_NEAR(states[33].p_wrist_W.z(), arm_state(33).p_wrist_W[2], 1e-6);
}

TEST_F(StoreExport, csv_has_one_row_per_arm_state) {
  const auto out = dir_.path / "s.csv";
  export_csv(data_, out);
  std::ifstream in(out);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,t_meas_ns,wx,wy,wz", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, kN);
}

TEST_F(StoreExport, session_without_arm_states_says_what_to_do) {
  data_.states.clear();
  try {
    export_c3d(data_, dir_.path / "x.c3d");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("no arm-state track"), std::string::npos);
  }
}

}  // namespace
}  // namespace armtrack::store

#include <armtrack/store/report.hpp>

namespace armtrack::store {
namespace {

TEST_F(StoreExport, report_is_self_contained_html_with_plots_and_matching_json) {
  const auto metrics = compute_metrics(data_.states);
  const auto quality = data_quality(data_.states, data_.detections, data_.imu);
  const auto html = report_html(data_, metrics, quality);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("Elbow flexion range of motion"), std::string::npos);
  EXPECT_NE(html.find("Data quality"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"));  // no external resource
  const auto text = metrics_json(data_, metrics, quality);
  const auto json = nlohmann::json::parse(text);  // throws on a malformed document
  EXPECT_DOUBLE_EQ(json["session"]["elbow_flexion_rom_deg"].get<double>(),
                   metrics.session.elbow_flexion_rom_deg);
  EXPECT_EQ(json["patient_id"], "P07");
  EXPECT_EQ(json["repetitions"].size(), metrics.repetitions.size());
  EXPECT_EQ(json["data_quality"]["arm_states"].get<std::int64_t>(), quality.arm_states);
  EXPECT_LT(text.find("\"armtrack_version\""), text.find("\"data_quality\""));  // keys in written order
}

}  // namespace
}  // namespace armtrack::store

TEST(StoreHtml, escapes_text_and_both_kinds_of_attribute_quotes) {
  EXPECT_EQ(armtrack::store::html_escape("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(armtrack::store::html_escape("refusion-1"), "refusion-1");
  EXPECT_EQ(armtrack::store::html_escape(""), "");
}
