#include "node_latency.hpp"

#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/listener.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/live/process.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/vision/frames_csv.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace armtrack::bench {

using namespace std::chrono_literals;

NodeLatency measure_node_latency(const std::filesystem::path& dir, const RenderedVideo& video) {
  NodeLatency r;
  live::default_to_loopback_config();
  const auto frames = dir / "node-frames.csv", samples = dir / "node-samples.csv";
  vision::write_frames_csv(frames, video.times);
  vision::write_colour_samples_csv(samples, video.samples);
  const std::string patient = "BV" + std::to_string(::getpid());

  dds::Participant p;
  dds::Subscriber sub(p, qos::partition_qos(qos::patient_partition(patient)));
  auto det_topic = qos::make_topic<armtrack_msg_Detection>(p);
  auto health_topic = qos::make_topic<armtrack_msg_NodeHealth>(p);
  auto det_reader = qos::make_reader(sub, det_topic);
  auto health_reader = qos::make_reader(sub, health_topic);
  std::mutex mutex;
  live::LatencyStats lat(1 << 16);
  int64_t first_ns = 0, last_ns = 0;
  std::vector<dds::Sample<armtrack_msg_Detection>> got;
  // Received in a listener: the time of receipt is when Cyclone delivers it, not a wake-up later.
  std::string take_error;
  dds::Listener listener([&](dds_entity_t) {
    const std::lock_guard lock(mutex);
    got.clear();
    try {  // nothing may unwind through Cyclone's C code
      while (det_reader.take(got, 64) > 0) {
      }
    } catch (const std::exception& e) {
      take_error = e.what();
    }
    const int64_t now = dds::now_ns();
    for (const auto& s : got) {
      if (!s.info.valid_data) continue;
      lat.add(static_cast<double>(now - s.data.t_exposure_ns) * 1e-3);
      if (first_ns == 0) first_ns = now;
      last_ns = now;
    }
  });
  det_reader.set_listener(listener.get());

  live::Child node("vision-node",
                   {live::self_dir() + "/armtrack-vision-node", "--video", video.video.string(), "--frames",
                    frames.string(), "--colour-samples", samples.string(), "--patient", patient},
                   (dir / "vision-node.log").string());
  const double duration_s = video.times.empty() ? 0.0 : video.times.back().t - video.times.front().t;
  const int code = node.wait(std::chrono::milliseconds(static_cast<int64_t>((duration_s + 30) * 1e3)));
  std::this_thread::sleep_for(300ms);  // the last detections and the final NodeHealth
  det_reader.set_listener(nullptr);
  if (!take_error.empty()) {
    r.error = "taking detections failed: " + take_error;
    return r;
  }
  if (code != 0) {
    r.error = "armtrack-vision-node exited with " + std::to_string(code) + " (" +
              (dir / "vision-node.log").string() + ")";
    return r;
  }
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> health;
  while (health_reader.take(health, 64) > 0) {
  }
  for (auto it = health.rbegin(); it != health.rend(); ++it)
    if (it->info.valid_data && std::string(it->data.topic) == "armtrack/detection") {
      r.grab_to_publish_p50_ms = it->data.latency_p50_us * 1e-3;
      r.grab_to_publish_p99_ms = it->data.latency_p99_us * 1e-3;
      break;
    }
  r.frames = lat.count();
  if (r.frames == 0) {
    r.error = "no Detection received from armtrack-vision-node";
    return r;
  }
  r.exposure_to_receipt_p50_ms = lat.percentile(0.5) * 1e-3;
  r.exposure_to_receipt_p99_ms = lat.percentile(0.99) * 1e-3;
  r.exposure_to_receipt_max_ms = lat.max() * 1e-3;
  if (last_ns > first_ns)
    r.rate_hz = static_cast<double>(r.frames - 1) / (static_cast<double>(last_ns - first_ns) * 1e-9);
  return r;
}

}  // namespace armtrack::bench
