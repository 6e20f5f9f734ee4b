// Issue 17: the vision node on a rendered video with an object of the band's exact colour in view and
// the band hidden for a second, a fusion node feeding it ArmState (session opener, simulated IMU on
// the node's clock, fusion node, vision node: separate processes on loopback DDS). No Detection may
// come from the look-alike, and the node's NodeHealth must name it; `armtrack monitor` shows it.
#include <armtrack/dds/clock.hpp>
#include <armtrack/qos/topics.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <signal.h>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "common/process.hpp"
#include "test_dir.hpp"

using namespace armtrack;
using armtrack::testing::Process;
using namespace std::chrono_literals;

namespace {

std::string exe(const std::string& name) { return armtrack::testing::bin_dir() + "/armtrack-" + name; }

// wrist_px.csv: per frame, hidden or not, and the look-alike's box (empty when none).
struct FrameTruth {
  bool hidden = false;
  cv::Rect lookalike;
};

std::vector<FrameTruth> read_truth(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<FrameTruth> out;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    FrameTruth t;
    t.hidden = c.size() > 4 && c[4] == "1";
    if (c.size() >= 12 && !c[8].empty())
      t.lookalike = cv::Rect(std::stoi(c[8]), std::stoi(c[9]), std::stoi(c[10]), std::stoi(c[11]));
    out.push_back(t);
  }
  return out;
}

// The last look-alike a vision node reported in `armtrack monitor --json`'s lines: {count, x, y, w, h}
// (all 0 when it never reported one).
std::array<double, 5> monitor_lookalike(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::array<double, 5> last{};
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("health")) continue;
    for (const auto& h : j["health"])
      if (h.value("node", "") == "vision" && h.value("lookalike_count", 0u) > 0) {
        const auto& b = h["lookalike_box_px"];
        last = {h["lookalike_count"].get<double>(), b[0].get<double>(), b[1].get<double>(),
                b[2].get<double>(), b[3].get<double>()};
      }
  }
  return last;
}

}  // namespace

TEST(VisionNodeLookalikes, no_detection_from_the_lookalike_and_node_health_names_it) {
  armtrack::io::testing::TempDir dir;
  const std::string s = (dir.path() / "s").string();
  {
    Process sim({exe("sim"), "--pattern", "circle", "--duration", "8", "--seed", "3", "-o", s});
    ASSERT_EQ(sim.wait(120s), 0);
    Process render({exe("render"), s, "--scene", "lookalike-hidden"});
    ASSERT_EQ(render.wait(120s), 0);
  }
  const auto truth = read_truth(std::filesystem::path(s) / "wrist_px.csv");
  ASSERT_FALSE(truth.empty());
  ASSERT_GT(truth.front().lookalike.area(), 0) << "the scene has no look-alike in view";

  const std::string patient = "VLA" + std::to_string(::getpid());
  dds::Participant participant;
  dds::Subscriber sub(participant, qos::partition_qos(qos::patient_partition(patient)));
  auto det_topic = qos::make_topic<armtrack_msg_Detection>(participant);
  auto health_topic = qos::make_topic<armtrack_msg_NodeHealth>(participant);
  auto det_reader = qos::make_reader(sub, det_topic);
  auto health_reader = qos::make_reader(sub, health_topic);

  Process session({exe("session"), "start", "--patient", patient, "--subject", s + "/subject.yaml",
                   "--camera", s + "/camera.yaml"});
  Process fusion({exe("fusion-node"), "--patients", patient});
  Process imu({exe("live-feed"), "--session", s, "--patients", patient, "--imu", "--clock-from-detections",
               "--wait", "60"});
  const auto monitor_log = dir.path() / "monitor.log";
  Process monitor({"/bin/sh", "-c",
                   "exec '" + exe("monitor") + "' --patient " + patient + " --json --interval 1 >'" +
                       monitor_log.string() + "' 2>&1"});
  Process vision({exe("vision-node"), "--video", s + "/video.avi", "--frames", s + "/frames.csv",
                  "--colour-samples", s + "/colour_samples.csv", "--patient", patient, "--health-period",
                  "0.5"});

  std::vector<dds::Sample<armtrack_msg_Detection>> dets;
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> health;
  const int64_t deadline = dds::now_ns() + 60'000'000'000LL;
  int rc = -1;
  while (dds::now_ns() < deadline && rc < 0) {
    det_reader.take(dets, 256);
    health_reader.take(health, 64);
    rc = vision.wait(20ms);
  }
  EXPECT_EQ(rc, 0) << "the vision node did not finish its video";
  det_reader.take(dets, 256);
  health_reader.take(health, 64);

  int ok = 0, on_lookalike = 0, hidden = 0, hidden_ok = 0;
  for (const auto& d : dets) {
    if (!d.info.valid_data || d.data.frame_number >= truth.size()) continue;
    const auto& t = truth[d.data.frame_number];
    const bool found = d.data.state == armtrack_msg_DETECTION_OK;
    hidden += t.hidden ? 1 : 0;
    hidden_ok += t.hidden && found ? 1 : 0;
    if (!found) continue;
    ++ok;
    const cv::Point p(static_cast<int>(d.data.u_px), static_cast<int>(d.data.v_px));
    if ((t.lookalike + cv::Size(6, 6) - cv::Point(3, 3)).contains(p)) ++on_lookalike;
  }
  EXPECT_GT(ok, static_cast<int>(truth.size()) * 2 / 3) << "the band was not followed";
  EXPECT_EQ(on_lookalike, 0) << "Detections from the look-alike";
  EXPECT_GE(hidden, 20);
  EXPECT_LE(hidden_ok, hidden / 20) << "Detections while the band was hidden";

  // The node's health: the look-alike counted, boxed where it is and said; the fusion's ArmState
  // received and used as the gate.
  std::map<std::string, armtrack_msg_NodeHealth> last;  // by topic
  for (const auto& h : health)
    if (h.info.valid_data && std::strcmp(h.data.node, "vision") == 0) last[h.data.topic] = h.data;
  ASSERT_TRUE(last.count("armtrack/detection")) << "no NodeHealth from the vision node";
  const auto& dh = last["armtrack/detection"];
  EXPECT_EQ(dh.lookalike_count, 1u) << dh.status;
  const cv::Rect& box = truth.front().lookalike;
  EXPECT_NEAR(dh.lookalike_box_px[0] + dh.lookalike_box_px[2] / 2, box.x + box.width / 2.0, 4.0);
  EXPECT_NEAR(dh.lookalike_box_px[1] + dh.lookalike_box_px[3] / 2, box.y + box.height / 2.0, 4.0);
  EXPECT_NEAR(dh.lookalike_box_px[2], box.width, 4.0);
  EXPECT_NE(std::string(dh.status).find("of the band's colour in view at"), std::string::npos) << dh.status;
  ASSERT_TRUE(last.count("armtrack/arm_state")) << "the vision node reports no ArmState subscription";
  const auto& ah = last["armtrack/arm_state"];
  EXPECT_TRUE(ah.reader);
  EXPECT_GT(ah.samples, 100u) << ah.status;
  unsigned long long gated = 0;
  const char* at = std::strstr(ah.status, "gates reacquisitions (");
  ASSERT_NE(at, nullptr) << ah.status;
  ASSERT_EQ(std::sscanf(at, "gates reacquisitions (%llu frames gated)", &gated), 1) << ah.status;
  EXPECT_GT(gated, truth.size() / 2) << "the fusion's gate was there for few frames: " << ah.status;

  // What someone watching the bus sees: the monitor's JSON names the look-alike where it is.
  monitor.signal(SIGINT);
  EXPECT_EQ(monitor.wait(10s), 0);
  const auto seen = monitor_lookalike(monitor_log);
  EXPECT_EQ(seen[0], 1.0) << "armtrack monitor did not show the look-alike";
  EXPECT_NEAR(seen[1] + seen[3] / 2, box.x + box.width / 2.0, 4.0);
  EXPECT_NEAR(seen[2] + seen[4] / 2, box.y + box.height / 2.0, 4.0);
}
