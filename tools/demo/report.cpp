#include "report.hpp"

#include <armtrack/estimator/batch.hpp>
#include <armtrack/io/evaluation.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace armtrack::demo {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The bus inputs as estimator inputs in measurement-time order (what the offline fuse gets).
void bus_inputs(const Watch& w, const live::TimeBase& base, std::vector<est::ImuMeasurement>& imu,
                std::vector<est::PixelDetection>& det) {
  for (const auto& s : w.imu_inputs()) imu.push_back(live::to_est(s, base));
  for (const auto& d : w.detection_inputs()) det.push_back(live::to_est(d, base));
  std::stable_sort(imu.begin(), imu.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  std::stable_sort(det.begin(), det.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
}

/// Median distance, px, of the bus detections (state OK) from the projected wrist of wrist_px.csv
/// (the renderer's truth per frame); NaN when the file is missing.
double tracker_px_error(const Watch& w, const std::string& wrist_csv, size_t& ok) {
  std::ifstream in(wrist_csv);
  std::vector<std::pair<double, double>> uv;
  std::string line;
  std::getline(in, line);  // header frame,t,u,v,...
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string f, t, u, v;
    std::getline(ss, f, ',');
    std::getline(ss, t, ',');
    std::getline(ss, u, ',');
    std::getline(ss, v, ',');
    uv.emplace_back(std::stod(u), std::stod(v));
  }
  std::vector<double> err;
  for (const auto& d : w.detection_inputs())
    if (d.state == armtrack_msg_DETECTION_OK && d.frame_number < uv.size())
      err.push_back(std::hypot(d.u_px - uv[d.frame_number].first, d.v_px - uv[d.frame_number].second));
  ok = err.size();
  return median(err);
}

void print_stream_figures(size_t arm_states, const Watch& w, const Summary& s) {
  const auto& lat = w.latency_all();
  std::printf(
      "arm states %zu, latency IMU publication -> ArmState receipt p50 %.3f ms p99 %.3f ms, deadline missed "
      "%llu, samples rejected %llu\n",
      arm_states, lat.percentile(0.5) * 1e-3, lat.percentile(0.99) * 1e-3,
      static_cast<unsigned long long>(s.deadline_missed),
      static_cast<unsigned long long>(s.samples_rejected));
}

void print_where(const Summary& s) {
  std::printf("session %s: folder %s (states.csv = the live arm states)\n", s.session_id.c_str(),
              s.dir.c_str());
  if (s.db.empty())
    std::printf("not recorded in a database (armtrack-recorder not built)\n");
  else if (s.recorded)
    std::printf("saved in %s as session %s (%s); see `armtrack sessions list%s%s`\n", s.db.c_str(),
                s.session_id.c_str(), s.db_status.c_str(), s.db_default ? "" : " --db ",
                s.db_default ? "" : s.db.c_str());
  else
    std::printf("NOT found in %s: %s\n", s.db.c_str(), s.db_status.c_str());
}

// The summary for scripts (nlohmann-json, keys in this order). A figure that does not exist (no
// truth: the accuracy keys; no clock measurement) is null.
// The lagged (fixed-lag, live) and smoothed (whole session, offline) tracks' figures beside them.
struct Tracks {
  const io::Evaluation* lagged = nullptr;
  const io::Evaluation* smoothed = nullptr;
  double lag_s = NAN;
};

void write_json(const std::string& path, const Summary& s, const io::Evaluation* live_eval,
                const io::Evaluation* offline_eval, size_t arm_states, const Watch& w, double px_error,
                const Tracks& tracks = {}) {
  using Json = nlohmann::ordered_json;
  const auto& lat = w.latency_all();
  const auto fig = [](const io::Evaluation* e, io::JointError io::Evaluation::*joint,
                      double io::JointError::*what) { return e ? (e->*joint).*what : NAN; };
  const Json j = {
      {"session_id", s.session_id},
      {"session_dir", s.dir},
      {"db", s.db},
      {"recorded", s.recorded},
      {"wrist_rmse_cm", fig(live_eval, &io::Evaluation::wrist, &io::JointError::rmse_cm)},
      {"elbow_rmse_cm", fig(live_eval, &io::Evaluation::elbow, &io::JointError::rmse_cm)},
      {"wrist_p99_cm", fig(live_eval, &io::Evaluation::wrist, &io::JointError::p99_cm)},
      {"elbow_p99_cm", fig(live_eval, &io::Evaluation::elbow, &io::JointError::p99_cm)},
      {"offline_wrist_rmse_cm", fig(offline_eval, &io::Evaluation::wrist, &io::JointError::rmse_cm)},
      {"offline_elbow_rmse_cm", fig(offline_eval, &io::Evaluation::elbow, &io::JointError::rmse_cm)},
      {"lagged_wrist_rmse_cm", fig(tracks.lagged, &io::Evaluation::wrist, &io::JointError::rmse_cm)},
      {"lagged_elbow_rmse_cm", fig(tracks.lagged, &io::Evaluation::elbow, &io::JointError::rmse_cm)},
      {"lagged_wrist_p99_cm", fig(tracks.lagged, &io::Evaluation::wrist, &io::JointError::p99_cm)},
      {"lagged_elbow_p99_cm", fig(tracks.lagged, &io::Evaluation::elbow, &io::JointError::p99_cm)},
      {"lagged_states", w.lagged_states().size()},
      {"lagged_lag_s", tracks.lag_s},
      {"smoothed_wrist_rmse_cm", fig(tracks.smoothed, &io::Evaluation::wrist, &io::JointError::rmse_cm)},
      {"smoothed_elbow_rmse_cm", fig(tracks.smoothed, &io::Evaluation::elbow, &io::JointError::rmse_cm)},
      {"arm_states", arm_states},
      {"deadline_missed", s.deadline_missed},
      {"samples_rejected", s.samples_rejected},
      {"latency_p50_us", lat.percentile(0.5)},
      {"latency_p99_us", lat.percentile(0.99)},
      {"imu_samples", w.imu_inputs().size()},
      {"detections", w.detection_inputs().size()},
      {"vision_source", s.vision_source},
      {"imu_source", s.imu_source},
      {"imu_minus_vision_clock_us", s.clock_offset_us.value_or(NAN)},
      {"tracker_px_error_median", px_error}};
  std::ofstream out(path);
  out << j.dump(-1, ' ', false, Json::error_handler_t::replace) << "\n";
  out.close();
  if (!out) {
    std::fprintf(stderr, "demo: could not write the summary to %s\n", path.c_str());
    return;
  }
  std::fprintf(stderr, "demo: summary written to %s\n", path.c_str());
}
}  // namespace

std::optional<double> imu_clock_offset_us(const std::vector<armtrack_msg_ImuSample>& imu,
                                          const std::vector<est::ImuMeasurement>& folder_imu,
                                          int64_t origin_ns) {
  std::vector<double> d;
  for (const auto& s : imu)
    if (s.sequence_number < folder_imu.size())
      d.push_back(
          static_cast<double>(s.t_meas_ns - origin_ns - std::llround(folder_imu[s.sequence_number].t * 1e9)) *
          1e-3);
  if (d.empty()) return std::nullopt;
  return median(d);
}

bool report(const io::SessionFolder& folder, const Watch& watch, const Summary& s,
            const std::string& json_path) {
  std::vector<est::ArmEstimate> live_states;
  for (const auto& a : watch.states()) live_states.push_back(live::to_est(a, s.time_base));
  if (live_states.empty()) {
    std::fprintf(stderr, "demo: no arm state arrived (see the node logs in %s)\n", s.dir.c_str());
    return false;
  }
  io::write_states_csv(s.dir + "/states.csv", live_states);
  io::EvalOptions eo;
  eo.skip_first_s = 1.0;  // the first second: the filter's initialisation window
  const auto live_eval = io::evaluate(live_states, folder.truth, eo);
  // The inputs the bus carried (the tracker's detections, the IMU as published), fused offline in
  // measurement-time order: the live result should be within 0.3 cm of it.
  std::vector<est::ImuMeasurement> imu;
  std::vector<est::PixelDetection> det;
  bus_inputs(watch, s.time_base, imu, det);
  io::write_detections_csv(s.dir + "/detections_live.csv", det);
  const auto offline = est::fuse_session(imu, det, folder.camera, folder.subject, {}, false);
  // Compared over the same span of time as the live states.
  std::vector<est::ArmEstimate> offline_span;
  for (const auto& e : offline.estimates)
    if (e.t >= live_states.front().t && e.t <= live_states.back().t) offline_span.push_back(e);
  eo.skip_first_s += live_states.front().t - (offline_span.empty() ? 0.0 : offline_span.front().t);
  const auto offline_eval =
      io::evaluate(offline_span.empty() ? offline.estimates : offline_span, folder.truth, eo);
  std::printf("\n%s\n%s\n", io::format_eval_table(live_eval, "live (DDS, arrival order)").c_str(),
              io::format_eval_table(offline_eval, "offline fuse (same bus inputs, time order)").c_str());
  std::printf("wrist RMSE live %.2f cm vs offline %.2f cm (difference %.2f cm); elbow %.2f vs %.2f cm\n",
              live_eval.wrist.rmse_cm, offline_eval.wrist.rmse_cm,
              live_eval.wrist.rmse_cm - offline_eval.wrist.rmse_cm, live_eval.elbow.rmse_cm,
              offline_eval.elbow.rmse_cm);
  // The lagged track as it came over the bus, and the whole session smoothed offline (the report's).
  std::vector<est::ArmEstimate> lagged_states;
  for (const auto& a : watch.lagged_states()) lagged_states.push_back(live::to_est(a, s.time_base));
  const auto smoothed = est::fuse_session(imu, det, folder.camera, folder.subject, {}, true);
  io::EvalOptions le;
  le.skip_first_s = 1.0 + (lagged_states.empty() ? 0.0 : live_states.front().t - lagged_states.front().t);
  const auto lagged_eval = io::evaluate(lagged_states, folder.truth, le);
  const auto smoothed_eval = io::evaluate(smoothed.estimates, folder.truth, eo);
  Tracks tracks{lagged_states.empty() ? nullptr : &lagged_eval, &smoothed_eval,
                watch.lagged_states().empty() ? NAN : watch.lagged_states().front().lag_s};
  if (!lagged_states.empty())
    std::printf("%s\n", io::format_eval_table(lagged_eval, "lagged (DDS, fixed-lag smoother)").c_str());
  std::printf(
      "wrist RMSE live %.2f cm, lagged (L %.2f s) %.2f cm, smoothed %.2f cm; elbow %.2f, %.2f, %.2f cm\n",
      live_eval.wrist.rmse_cm, tracks.lag_s, tracks.lagged ? lagged_eval.wrist.rmse_cm : NAN,
      smoothed_eval.wrist.rmse_cm, live_eval.elbow.rmse_cm, tracks.lagged ? lagged_eval.elbow.rmse_cm : NAN,
      smoothed_eval.elbow.rmse_cm);
  print_stream_figures(live_states.size(), watch, s);
  size_t ok = 0;
  const double px = tracker_px_error(watch, s.dir + "/wrist_px.csv", ok);
  std::printf(
      "inputs: IMU %zu samples from %s; %zu detections (%zu with the band, median %.2f px from the "
      "projected wrist) from %s",
      imu.size(), s.imu_source.c_str(), det.size(), ok, px, s.vision_source.c_str());
  if (s.clock_offset_us) std::printf("; IMU clock - vision clock %+.3f us", *s.clock_offset_us);
  std::printf("\n");
  print_where(s);
  if (!json_path.empty())
    write_json(json_path, s, &live_eval, &offline_eval, live_states.size(), watch, px, tracks);
  return true;
}

bool report_live(const Watch& watch, const Summary& s, const std::string& json_path) {
  std::vector<est::ArmEstimate> live_states;
  for (const auto& a : watch.states()) live_states.push_back(live::to_est(a, s.time_base));
  if (!live_states.empty()) io::write_states_csv(s.dir + "/states.csv", live_states);
  std::printf("\nreal sensors: no truth, so no accuracy table\n");
  std::printf("IMU %zu samples from %s; %zu detections from %s\n", watch.imu_inputs().size(),
              s.imu_source.c_str(), watch.detection_inputs().size(), s.vision_source.c_str());
  print_stream_figures(live_states.size(), watch, s);
  print_where(s);
  if (!json_path.empty()) write_json(json_path, s, nullptr, nullptr, live_states.size(), watch, NAN);
  return !live_states.empty();
}

}  // namespace armtrack::demo
