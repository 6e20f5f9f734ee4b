// armtrack-live-feed: replays a session folder's imu.csv and/or detections.csv onto the bus in real
// time, for one or many patients; optionally opens the sessions itself, or publishes malformed
// samples. Used by `armtrack demo` when no vision node exists (simulated detections instead of
// pixels, said so), by the live fault tests and by armtrack-bench-live.
//
// Clock: sample time t (s) of the folder goes out at wall time t0 + t, with t0 = the patient's
// SessionInfo t_start_ns + --lead; detections additionally --camera-latency later (a webcam's
// latency: they arrive after newer IMU samples). A feed restarted mid-session resumes at "now".
// With --clock-from-detections, t0 is instead read off the first Detection on the bus (the vision
// node running the folder's rendered video.avi with frames.csv): origin = t_exposure - t_frame, so
// the IMU and the real tracker's detections share one session clock (see clock.hpp).
#include "clock.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/live/convert.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/session.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/topics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <thread>

using namespace armtrack;
using namespace std::chrono_literals;

namespace {

struct FeedOptions {
  std::string session_dir;       // session folder
  std::string patients = "P1";   // patient codes, comma-separated
  bool imu = false;              // publish imu.csv
  bool detections = false;       // publish detections.csv
  bool open_session = false;     // publish the SessionInfo ourselves (subject/camera from the folder)
  bool malformed = false;        // publish malformed IMU samples (NaN, wrong sensor, backwards, future)
  int64_t loop = 1;              // play the folder this many times, back to back (a soak run)
  bool stamp_now = false;        // paced by the steady clock, stamped with the wall clock at publication
                                 // (as a sensor node stamps on receipt: a wall-clock step shows in them)
  double lead = 1.0;             // s between the session start and sample time 0
  double camera_latency = 0.04;  // s from exposure to publication of a detection
  double duration = 0.0;         // s; 0 = until the folder ends
  int64_t sensor_id = 0;
  int64_t camera_id = 0;
  std::string pattern;
  bool clock_from_detections = false;  // t0 from the vision node's first Detection (frames.csv)
  double wait = 120.0;                 // s to wait for that Detection
};

/// The vision node's session origin, from the first Detection of `partition` it publishes.
bool origin_from_detections(const dds::Participant& participant, const std::string& partition,
                            const std::string& frames_csv, double wait_s, int64_t& origin_ns) {
  const std::vector<double> frame_t = demo::read_frame_times(frames_csv);
  dds::Subscriber sub(participant, qos::partition_qos(partition));
  auto topic = qos::make_topic<armtrack_msg_Detection>(participant);
  auto reader = qos::make_reader(sub, topic);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  std::vector<dds::Sample<armtrack_msg_Detection>> got;
  while (std::chrono::steady_clock::now() < end && !live::stop_requested()) {
    got.clear();
    reader.take(got, 64);
    for (const auto& d : got)
      if (d.info.valid_data)
        if (const auto o = demo::session_origin_ns(d.data, frame_t)) {
          origin_ns = *o;
          return true;
        }
    std::this_thread::sleep_for(1ms);
  }
  return false;
}

struct Patient {
  std::string code;
  std::unique_ptr<dds::Publisher> pub;
  std::unique_ptr<dds::Writer<armtrack_msg_SessionInfo>> session;
  std::unique_ptr<dds::Writer<armtrack_msg_ImuSample>> imu;
  std::unique_ptr<dds::Writer<armtrack_msg_Detection>> det;
  std::unique_ptr<dds::Subscriber> sub;
  std::unique_ptr<dds::Reader<armtrack_msg_SessionInfo>> session_reader;
  armtrack_msg_SessionInfo info{};
  int64_t t0_ns = 0;
};

/// The session start of a patient: ours, or the open SessionInfo seen on its partition.
bool find_session(Patient& p, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  std::vector<dds::Sample<armtrack_msg_SessionInfo>> got;
  while (std::chrono::steady_clock::now() < end && !live::stop_requested()) {
    got.clear();
    p.session_reader->take(got);
    for (const auto& s : got)
      if (s.info.valid_data && s.data.state == armtrack_msg_SESSION_OPEN &&
          s.data.t_start_ns >= p.info.t_start_ns)
        p.info = s.data;
    if (p.info.t_start_ns > 0) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

armtrack_msg_ImuSample imu_msg(const est::ImuMeasurement& m, const Patient& p, uint64_t seq, int64_t sensor) {
  armtrack_msg_ImuSample s{};
  live::set_text(s.patient_id, p.code);
  live::set_text(s.session_id, p.info.session_id);
  s.sensor_id = static_cast<uint32_t>(sensor);
  s.sequence_number = seq;
  s.t_meas_ns = p.t0_ns + static_cast<int64_t>(std::llround(m.t * 1e9));
  s.q_W_B = {m.q_W_B.w(), m.q_W_B.x(), m.q_W_B.y(), m.q_W_B.z()};
  s.f_B = {m.f_B.x(), m.f_B.y(), m.f_B.z()};
  s.omega_B = {m.omega_B.x(), m.omega_B.y(), m.omega_B.z()};
  s.flags = armtrack_msg_IMU_ORIENTATION_VALID | armtrack_msg_IMU_ACCEL_VALID | armtrack_msg_IMU_GYRO_VALID;
  return s;
}

armtrack_msg_Detection det_msg(const est::PixelDetection& d, const Patient& p, uint64_t frame,
                               int64_t camera) {
  armtrack_msg_Detection s{};
  live::set_text(s.patient_id, p.code);
  live::set_text(s.session_id, p.info.session_id);
  s.camera_id = static_cast<uint32_t>(camera);
  s.frame_number = frame;
  s.t_exposure_ns = p.t0_ns + static_cast<int64_t>(std::llround(d.t * 1e9));
  s.state = d.uv_px ? armtrack_msg_DETECTION_OK : armtrack_msg_DETECTION_OCCLUDED;
  s.u_px = d.uv_px ? d.uv_px->x() : 0.0;
  s.v_px = d.uv_px ? d.uv_px->y() : 0.0;
  s.confidence = d.uv_px ? 1.0 : 0.0;
  return s;
}

/// The k-th malformed sample, cycling through the kinds the fusion must reject.
armtrack_msg_ImuSample malformed(armtrack_msg_ImuSample s, uint64_t k, int64_t now) {
  switch (k % 4) {
    case 0:
      s.f_B.y = std::numeric_limits<double>::quiet_NaN();
      s.t_meas_ns = now;
      break;
    case 1:
      s.sensor_id += 77;
      s.t_meas_ns = now;
      break;  // wrong sensor id
    case 2:
      s.t_meas_ns = now - 300'000'000;
      break;  // time going backwards
    default:
      s.t_meas_ns = now + 30'000'000'000;
      break;  // from the future
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  FeedOptions o;
  live::Options opts("armtrack-live-feed",
                     "Replay a session folder's IMU/detections onto the bus in real time.");
  opts.add("session", o.session_dir, "session folder (imu.csv, detections.csv, camera.yaml, subject.yaml)");
  opts.add("patients", o.patients, "patient codes, comma-separated");
  opts.add("imu", o.imu, "publish imu.csv as ImuSample");
  opts.add("detections", o.detections, "publish detections.csv as Detection");
  opts.add("open-session", o.open_session,
           "publish the SessionInfo (subject/camera from the folder) ourselves");
  opts.add("loop", o.loop, "play the folder this many times back to back, sample times continuing");
  opts.add("stamp-now", o.stamp_now,
           "pace by the steady clock and stamp each sample with the wall clock when it is published");
  opts.add("malformed", o.malformed,
           "publish malformed IMU samples beside (NaN, wrong sensor, backwards, future)");
  opts.add("lead", o.lead, "seconds from the session start to sample time 0");
  opts.add("camera-latency", o.camera_latency, "seconds from exposure to publication of a detection");
  opts.add("duration", o.duration, "seconds of the folder to play; 0 = all");
  opts.add("sensor-id", o.sensor_id, "ImuSample.sensor_id");
  opts.add("camera-id", o.camera_id, "Detection.camera_id");
  opts.add("pattern", o.pattern, "pattern name in an opened SessionInfo");
  opts.add("clock-from-detections", o.clock_from_detections,
           "sample time 0 = the origin of the vision node's detections of the folder's video (frames.csv)");
  opts.add("wait", o.wait, "with --clock-from-detections: seconds to wait for the first detection");
  if (auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::install_stop_handler();
  try {
    io::SessionFolder folder = io::read_session_folder(o.session_dir);
    dds::Participant participant;
    auto t_ses = qos::make_topic<armtrack_msg_SessionInfo>(participant);
    auto t_imu = qos::make_topic<armtrack_msg_ImuSample>(participant);
    auto t_det = qos::make_topic<armtrack_msg_Detection>(participant);
    std::vector<Patient> patients;
    for (const auto& code : live::split_list(o.patients)) {
      Patient p;
      p.code = code;
      const auto part = qos::patient_partition(code);
      p.pub = std::make_unique<dds::Publisher>(participant, qos::partition_qos(part));
      if (o.imu || o.malformed)
        p.imu = std::make_unique<dds::Writer<armtrack_msg_ImuSample>>(qos::make_writer(*p.pub, t_imu));
      if (o.detections)
        p.det = std::make_unique<dds::Writer<armtrack_msg_Detection>>(qos::make_writer(*p.pub, t_det));
      if (o.open_session) {
        p.session = std::make_unique<dds::Writer<armtrack_msg_SessionInfo>>(qos::make_writer(*p.pub, t_ses));
        live::SessionSpec spec{code,
                               folder.subject,
                               folder.camera,
                               static_cast<uint32_t>(o.camera_id),
                               static_cast<uint32_t>(o.sensor_id),
                               o.pattern};
        const int64_t t = dds::now_ns();
        p.info = live::make_session_info(spec, live::make_session_id(t), t);
        p.session->write(p.info, t);
      } else {
        p.sub = std::make_unique<dds::Subscriber>(participant, qos::partition_qos(part));
        p.session_reader =
            std::make_unique<dds::Reader<armtrack_msg_SessionInfo>>(qos::make_reader(*p.sub, t_ses));
        if (!find_session(p, 30s)) {
          std::fprintf(stderr, "armtrack-live-feed: no open session for patient %s within 30 s\n",
                       code.c_str());
          return 1;
        }
      }
      p.t0_ns = p.info.t_start_ns + static_cast<int64_t>(o.lead * 1e9);
      patients.push_back(std::move(p));
    }
    // One merged timeline (same for every patient): IMU at t, detections at t + camera latency.
    struct Event {
      double t_pub;
      bool imu;
      size_t i;
    };
    std::vector<Event> events;
    const double t_end = o.duration > 0 ? o.duration : std::numeric_limits<double>::infinity();
    if (o.imu || o.malformed)
      for (size_t i = 0; i < folder.imu.size(); ++i)
        if (folder.imu[i].t <= t_end) events.push_back({folder.imu[i].t, true, i});
    if (o.detections)
      for (size_t i = 0; i < folder.detections.size(); ++i)
        if (folder.detections[i].t <= t_end)
          events.push_back({folder.detections[i].t + o.camera_latency, false, i});
    std::stable_sort(events.begin(), events.end(),
                     [](const Event& a, const Event& b) { return a.t_pub < b.t_pub; });
    if (o.clock_from_detections) {
      int64_t origin = 0;
      const std::string part = qos::patient_partition(patients.front().code);
      if (!origin_from_detections(participant, part, o.session_dir + "/frames.csv", o.wait, origin)) {
        std::fprintf(stderr, "armtrack-live-feed: no Detection on %s within %.0f s\n", part.c_str(), o.wait);
        return 1;
      }
      for (auto& p : patients) p.t0_ns = origin;
      std::fprintf(stderr, "armtrack-live-feed: sample time 0 = %s (the vision node's clock), %.1f ms ago\n",
                   live::format_utc(origin).c_str(), static_cast<double>(dds::now_ns() - origin) * 1e-6);
    }
    const int64_t t0 = patients.front().t0_ns;
    uint64_t published = 0, skipped = 0, bad = 0;
    // --stamp-now: the schedule runs on the steady clock (a wall-clock step does not pause it).
    const int64_t steady_to_wall = dds::now_ns() - steady_ns();
    // --loop: lap k plays the folder again k periods later (times and sequence numbers continue).
    const double period_s =
        folder.imu.empty()
            ? 0.0
            : folder.imu.back().t + (folder.imu.size() > 1 ? folder.imu[1].t - folder.imu[0].t : 0.01);
    for (int64_t lap = 0; lap < std::max<int64_t>(1, o.loop) && !live::stop_requested(); ++lap) {
      const int64_t shift = static_cast<int64_t>(std::llround(static_cast<double>(lap) * period_s * 1e9));
      for (auto& p : patients) p.t0_ns = t0 + shift;
      for (const auto& e : events) {
        if (live::stop_requested()) break;
        const int64_t due = t0 + shift + static_cast<int64_t>(e.t_pub * 1e9);
        const int64_t now = o.stamp_now ? steady_ns() + steady_to_wall : dds::now_ns();
        if (now - due > 50'000'000) {  // long past (a restarted feed): skip to the present
          ++skipped;
          continue;
        }
        if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
        for (auto& p : patients) {
          if (e.imu) {
            auto s = imu_msg(folder.imu[e.i], p, e.i + static_cast<uint64_t>(lap) * folder.imu.size(),
                             o.sensor_id);
            if (o.stamp_now) s.t_meas_ns = dds::now_ns();
            if (o.malformed) p.imu->write(malformed(s, bad++, dds::now_ns()));
            if (o.imu) p.imu->write(s);
          } else {
            auto d = det_msg(folder.detections[e.i], p,
                             e.i + static_cast<uint64_t>(lap) * folder.detections.size(), o.camera_id);
            if (o.stamp_now) d.t_exposure_ns = dds::now_ns() - static_cast<int64_t>(o.camera_latency * 1e9);
            p.det->write(d);
          }
          ++published;
        }
      }
    }
    std::fprintf(stderr,
                 "armtrack-live-feed: %llu samples published (%llu malformed), %llu skipped as past\n",
                 static_cast<unsigned long long>(published), static_cast<unsigned long long>(bad),
                 static_cast<unsigned long long>(skipped));
    if (o.open_session) {
      const int64_t t = dds::now_ns();
      for (auto& p : patients) p.session->write(live::closed(p.info, t), t);
    }
    std::this_thread::sleep_for(300ms);  // reliable delivery of the last samples
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-live-feed: %s\n", e.what());
    return 1;
  }
  return 0;
}
