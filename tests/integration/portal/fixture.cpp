// armtrack-portal-fixture: test data for the portal's browser tests and benchmark.
//   store   --db F --patients A,B --sessions N [--duration S] [--days-apart D] [--long S]
//           sessions of an arm raising and bending (consistent positions and angles), the newest
//           ending now; their range of motion grows over the weeks; --long adds one session of S s
//   index   --index LOC --patients N --sessions M --account NAME --password PW
//           a big index (figures only, no store data) with NAME assigned to every patient
//   publish --patient P [--rate HZ] [--duration S] [--lagged] [--ambiguous-after S]
//           [--link-status TEXT]: live arm states on the DDS bus, flexion = 30 + 0.1 (seq % 900) + 0.04
#include <armtrack/dds/clock.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/live/session.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/portal/bus.hpp>
#include <armtrack/portal/index.hpp>
#include <armtrack/portal/password.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/store/session_writer.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "fixtures.hpp"

using namespace armtrack;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kDayNs = 86400LL * 1'000'000'000LL;

std::int64_t now_ns() { return dds::now_ns(); }

std::map<std::string, std::string> flags(int argc, char** argv) {
  std::map<std::string, std::string> m;
  for (int i = 2; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) continue;
    m[k.substr(2)] = i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0 ? argv[++i] : "1";
  }
  return m;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  for (std::size_t a = 0, b; a <= s.size(); a = b + 1) {
    b = s.find(',', a);
    if (b == std::string::npos) b = s.size();
    if (b > a) out.push_back(s.substr(a, b - a));
  }
  return out;
}

/// The arm in the sagittal plane (forward = +y, up = +z): elevation e and flexion f in degrees.
store::ArmStateRecord arm(double e_deg, double f_deg, std::int64_t t, std::uint64_t seq) {
  const double e = e_deg * kPi / 180, a = (e_deg + f_deg) * kPi / 180;
  store::ArmStateRecord r;
  r.sequence_number = seq;
  r.t_meas_ns = r.t_recv_ns = t;
  r.p_shoulder_W = {0.0, 0.0, 1.4};
  r.p_elbow_W = {0.0, 0.30 * std::sin(e), 1.4 - 0.30 * std::cos(e)};
  r.p_wrist_W = {0.0, r.p_elbow_W[1] + 0.25 * std::sin(a), r.p_elbow_W[2] - 0.25 * std::cos(a)};
  r.elbow_flexion_deg = f_deg;
  r.shoulder_elevation_deg = e_deg;
  r.shoulder_plane_deg = 90;
  r.flags = store::kArmVisionUsed;
  return r;
}

void write_session(store::SessionWriter& w, const std::string& patient, int n, std::int64_t start,
                   double duration, double progress) {
  auto m = store::testing::meta(patient, "S" + std::to_string(start / 1'000'000'000), start);
  m.pattern = "reach";
  m.subject.forward_W = Eigen::Vector3d::UnitY();
  // Upper-arm sessions are not re-fused for the figures (as `sessions report`): the synthetic IMU
  // samples are not a real recording, the arm states are the data.
  m.subject.imu_segment = est::ImuSegment::kUpperArm;
  const auto key = w.open_session(m);
  const auto count = static_cast<std::uint64_t>(duration * 100);
  const double peak = 80 + 40 * progress, lift = 30 + 30 * progress;
  const double hidden = 0.05 + 0.2 * ((n * 7) % 5) / 4.0;  // share of frames with the band hidden
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::int64_t t = start + static_cast<std::int64_t>(i) * 10'000'000;
    const double ph = 2 * kPi * 0.25 * static_cast<double>(i) * 0.01;
    auto a = arm(20 + lift * 0.5 * (1 - std::cos(ph)), 20 + (peak - 20) * 0.5 * (1 - std::cos(ph)), t, i);
    const bool dark = std::fmod(static_cast<double>(i) * 0.01, 10.0) < 10.0 * hidden;
    if (dark) a.flags = store::kArmInertialOnly;
    w.append(key, store::testing::imu(i, start));
    w.append(key, a);
    if (i % 4 == 0) {
      auto d = store::testing::detection(i / 4, start);
      d.state = dark ? store::DetectionState::kOccluded : store::DetectionState::kOk;
      w.append(key, d);
    }
  }
  w.close_session(key, start + static_cast<std::int64_t>(count) * 10'000'000);
}

int make_store(std::map<std::string, std::string>& f) {
  const auto patients = split(f["patients"]);
  const int n = std::stoi(f.count("sessions") ? f["sessions"] : "3");
  const double duration = std::stod(f.count("duration") ? f["duration"] : "20");
  const double apart = std::stod(f.count("days-apart") ? f["days-apart"] : "2");
  store::WriterOptions wo;
  wo.overflow = store::OverflowPolicy::kBlock;
  store::SessionWriter w(f["db"], wo);
  const std::int64_t end = now_ns() - 3600LL * 1'000'000'000;
  int written = 0;
  for (std::size_t p = 0; p < patients.size(); ++p)
    for (int k = 0; k < n; ++k) {
      const auto start = end - static_cast<std::int64_t>((n - 1 - k) * apart * kDayNs) -
                         static_cast<std::int64_t>(p) * 60'000'000'000;
      write_session(w, patients[p], written++, start, duration,
                    n > 1 ? static_cast<double>(k) / (n - 1) : 1.0);
    }
  if (f.count("long"))
    write_session(w, patients.at(0), written++, end - 2 * 3600LL * 1'000'000'000, std::stod(f["long"]), 1.0);
  w.flush();
  std::printf("store %s: %d sessions\n", f["db"].c_str(), written);
  return w.error().empty() ? 0 : 1;
}

int make_index(std::map<std::string, std::string>& f) {
  auto index = portal::open_index(f["index"]);
  const int patients = std::stoi(f["patients"]), sessions = std::stoi(f["sessions"]);
  const auto id = index->add_account({0, f["account"], portal::Role::kClinician,
                                      portal::hash_password(f["password"]), false, now_ns(), now_ns()});
  const std::int64_t now = now_ns();
  for (int p = 0; p < patients; ++p) {
    char code[16];
    std::snprintf(code, sizeof code, "PAT%03d", p);
    index->ensure_patient(code, now);
    index->assign(id, code);
    index->set_thresholds(code, {5, 10, 0.2, 72});
    const int per = sessions / patients;
    for (int k = 0; k < per; ++k) {
      portal::SessionSummary s;
      s.patient = code;
      s.session_id = "S" + std::to_string(p) + "-" + std::to_string(k);
      s.store_key = 1 + p * per + k;
      // Every fifth patient has stopped 4 days ago; others have a last session with an alert.
      s.t_start_ns = now - static_cast<std::int64_t>(per - k) * kDayNs / 2 - (p % 5 == 1 ? 4 * kDayNs : 0);
      s.t_end_ns = s.t_last_sample_ns = s.t_start_ns + 900LL * 1'000'000'000;
      s.status = "complete";
      s.pattern = "reach";
      s.has_metrics = true;
      s.track = "smoothed";
      s.duration_s = 900;
      const double progress = static_cast<double>(k) / per;
      s.elbow_rom_deg = 60 + 40 * progress + (k % 7);
      s.elbow_max_deg = 90 + 30 * progress + (k % 5);
      s.shoulder_range_deg = 40 + 30 * progress;
      s.sparc = -2.5 + progress;
      s.ldlj = -12 + 4 * progress;
      s.fraction_vision = 0.85;
      s.fraction_occluded = 0.05 + 0.02 * (k % 4);
      s.fraction_inertial = 0.03;
      s.repetitions = 10 + k % 5;
      if (k == per - 1 && p % 5 == 2) s.elbow_max_deg -= 25;      // peak flexion dropped
      if (k == per - 1 && p % 5 == 3) s.fraction_inertial = 0.3;  // poor tracking
      index->upsert_session(s);
    }
  }
  std::printf("index %s: %d patients, %d sessions\n", index->describe().c_str(), patients, sessions);
  return 0;
}

int publish(std::map<std::string, std::string>& f) {
  live::install_stop_handler();
  const std::string patient = f["patient"];
  const double rate = std::stod(f.count("rate") ? f["rate"] : "100");
  const double duration = std::stod(f.count("duration") ? f["duration"] : "30");
  const double ambiguous_after = f.count("ambiguous-after") ? std::stod(f["ambiguous-after"]) : 1e9;
  dds::Participant p;
  dds::Publisher pub(p, qos::partition_qos(qos::patient_partition(patient)));
  auto t_arm = qos::make_topic<armtrack_msg_ArmState>(p);
  const auto q = qos::topic_qos(qos::Stream::kArmState);
  dds::Topic<armtrack_msg_ArmState> t_lag(p, portal::kLaggedArmStateTopic, &q);
  auto t_info = qos::make_topic<armtrack_msg_SessionInfo>(p);
  auto t_health = qos::make_topic<armtrack_msg_NodeHealth>(p);
  auto w_arm = qos::make_writer(pub, t_arm);
  dds::Writer<armtrack_msg_ArmState> w_lag(pub, t_lag, qos::writer_qos(qos::Stream::kArmState));
  auto w_info = qos::make_writer(pub, t_info);
  auto w_health = qos::make_writer(pub, t_health);
  const auto t0 = now_ns();
  const auto session = live::make_session_id(t0);
  live::SessionSpec spec;
  spec.patient_id = patient;
  spec.pattern = "reach";
  spec.subject.forward_W = Eigen::Vector3d::UnitY();
  w_info.write(live::make_session_info(spec, session, t0));
  w_arm.wait_for_readers(1, DDS_SECS(10));
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
  auto next = std::chrono::steady_clock::now();
  std::uint64_t seq = 0;
  std::int64_t last_health = 0;
  while (!live::stop_requested() && static_cast<double>(now_ns() - t0) * 1e-9 < duration) {
    ++seq;
    const double flex = 30 + 0.1 * static_cast<double>(seq % 900) + 0.04;
    const auto r = arm(45, flex, now_ns(), seq);
    armtrack_msg_ArmState a{};
    live::set_text(a.patient_id, patient);
    live::set_text(a.session_id, session);
    a.sequence_number = seq;
    a.p_shoulder_W = {r.p_shoulder_W[0], r.p_shoulder_W[1], r.p_shoulder_W[2]};
    a.p_elbow_W = {r.p_elbow_W[0], r.p_elbow_W[1], r.p_elbow_W[2]};
    a.p_wrist_W = {r.p_wrist_W[0], r.p_wrist_W[1], r.p_wrist_W[2]};
    a.elbow_flexion_deg = flex;
    a.shoulder_elevation_deg = 45;
    a.shoulder_plane_deg = 90;
    a.flags = static_cast<double>(now_ns() - t0) * 1e-9 > ambiguous_after ? (1u | 32u) : 1u;
    a.t_meas_ns = a.t_input_source_ns = now_ns();
    w_arm.write(a);
    if (f.count("lagged")) {
      a.track = armtrack_msg_TRACK_LAGGED;
      a.lag_s = 0.25;
      w_lag.write(a);
    }
    if (a.t_meas_ns - last_health > 1'000'000'000 && f.count("link-status")) {
      last_health = a.t_meas_ns;
      armtrack_msg_NodeHealth h{};
      live::set_text(h.node, "link");
      live::set_text(h.topic, "hospital");
      live::set_text(h.patient_id, patient);
      h.t_ns = a.t_meas_ns;
      h.alive = true;
      h.rate_hz = rate;
      h.expected_rate_hz = rate;
      live::set_text(h.status, f["link-status"]);
      w_health.write(h);
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::printf("published %llu arm states of %s in session %s\n", static_cast<unsigned long long>(seq),
              patient.c_str(), session.c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: armtrack-portal-fixture store|index|publish --flags (see the source)\n");
    return 2;
  }
  auto f = flags(argc, argv);
  const std::string cmd = argv[1];
  try {
    if (cmd == "store") return make_store(f);
    if (cmd == "index") return make_index(f);
    if (cmd == "publish") return publish(f);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-portal-fixture: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "armtrack-portal-fixture: unknown command %s\n", cmd.c_str());
  return 2;
}
