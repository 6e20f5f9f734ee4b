#include <armtrack/live/convert.hpp>
#include <armtrack/live/fusion.hpp>
#include <armtrack/live/session.hpp>
#include <armtrack/qos/profiles.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace armtrack::live {

std::optional<est::Method> parse_method(const std::string& name) {
  if (name == "ekf-lm") return est::Method::kEkfLm;
  if (name == "ekf") return est::Method::kEkf;
  if (name == "inertial") return est::Method::kInertial;
  if (name == "deterministic") return est::Method::kDeterministic;
  return std::nullopt;
}

PatientFusion::PatientFusion(std::string patient_id, FusionOptions options)
    : patient_(std::move(patient_id)), options_(options), imu_gate_(options.gate), det_gate_(options.gate) {
  imu_in_.expected_rate_hz = qos::profile(qos::Stream::kImu).nominal_rate_hz;
  det_in_.expected_rate_hz = qos::profile(qos::Stream::kDetection).nominal_rate_hz;
  arm_out_.expected_rate_hz = qos::profile(qos::Stream::kArmState).nominal_rate_hz;
}

std::string PatientFusion::session_id() const {
  return session_ ? std::string(session_->session_id) : std::string();
}

int64_t PatientFusion::session_clock(int64_t wall_ns) const {
  return session_ ? session_clock_ns(*session_, wall_ns) : wall_ns;
}

void PatientFusion::make_tracker() {
  est::TrackerOptions t;
  const est::Subject subject = to_est(session_->subject);
  const auto chosen = parse_method(options_.method);
  t.method = chosen ? *chosen
                    : (subject.imu_segment == est::ImuSegment::kUpperArm ? est::Method::kDeterministic
                                                                         : est::Method::kEkfLm);
  t.history_s = options_.history_s;
  t.orientation.enabled = options_.gyro_aided_orientation;
  t.lagged = options_.lag_s >= 0.0 && t.method != est::Method::kDeterministic;
  t.fixed_lag.lag_s = std::max(options_.lag_s, 0.0);
  tracker_ = std::make_unique<est::Tracker>(to_est(session_->camera), subject, t);
}

void PatientFusion::end_tracker() {
  if (tracker_) {
    tracker_->finish_lagged();
    collect_lagged();
  }
  tracker_.reset();
  fed_.clear();
}

void PatientFusion::collect_lagged() {
  for (const est::ArmEstimate& e : tracker_->take_lagged()) {
    // The smoother gives each fed sample at most once, in order: drop the stamps of those it skipped.
    while (!fed_.empty() && fed_.front().t < e.t - 1e-9) fed_.pop_front();
    if (fed_.empty()) break;
    const FedImu f = fed_.front();
    fed_.pop_front();
    armtrack_msg_ArmState out = to_msg(e, armtrack_msg_TRACK_LAGGED, tracker_->options().fixed_lag.lag_s);
    if (note_non_finite(out, "lagged")) continue;
    set_text(out.patient_id, patient_);
    set_text(out.session_id, session_ ? session_->session_id : "");
    out.sequence_number = lagged_sequence_++;
    out.t_meas_ns = f.t_meas_ns;
    out.t_input_source_ns = f.source_ts_ns;
    if (session_ && session_->playback) out.flags |= armtrack_msg_ARM_PLAYBACK;
    lagged_out_.push_back(out);
  }
}

std::vector<armtrack_msg_ArmState> PatientFusion::take_lagged() {
  std::vector<armtrack_msg_ArmState> out;
  out.swap(lagged_out_);
  return out;
}

void PatientFusion::open(const armtrack_msg_SessionInfo& info) {
  end_tracker();
  session_ = info;
  make_tracker();
  imu_gate_.reset_order();
  det_gate_.reset_order();
  sequence_ = 0;
}

bool PatientFusion::on_session(const armtrack_msg_SessionInfo& info) {
  const std::string id = info.session_id;
  if (info.state == armtrack_msg_SESSION_CLOSED) {
    if (!session_ || id != session_->session_id) return false;
    end_tracker();
    session_.reset();
    return true;
  }
  if (const std::string why = session_problem(info); !why.empty()) {
    ++sessions_refused_;
    last_refusal_ = "session " + id + " refused: " + why;
    if ((sessions_refused_ & (sessions_refused_ - 1)) == 0)  // 1st, 2nd, 4th, ...: a flood stays readable
      std::fprintf(stderr, "fusion: patient %s: %s (%llu so far)\n", patient_.c_str(), last_refusal_.c_str(),
                   static_cast<unsigned long long>(sessions_refused_));
    return false;
  }
  if (session_ && id == session_->session_id) {
    // Same session, updated (e.g. playback paused/resumed): keep the tracker.
    session_ = info;
    return false;
  }
  // A newer session replaces an older one; an older one arriving late is ignored.
  if (session_ && info.t_start_ns < session_->t_start_ns) return false;
  open(info);
  return true;
}

bool PatientFusion::on_session_gone(const std::string& session_id) {
  if (!session_ || session_id != session_->session_id) return false;
  end_tracker();
  session_.reset();
  return true;
}

std::optional<armtrack_msg_ArmState> PatientFusion::on_imu(const armtrack_msg_ImuSample& s,
                                                           int64_t source_ts_ns, int64_t now_ns) {
  note_clock(now_ns);
  last_imu_wall_ns_ = now_ns;
  ++imu_in_.samples;
  imu_in_.rate.tick();
  if (!session_) {
    ++no_session_dropped_;
    return std::nullopt;
  }
  const int64_t now_s = session_clock(now_ns);
  const int64_t sensor = options_.check_sensor_id ? static_cast<int64_t>(session_->imu_sensor_id) : -1;
  if (imu_gate_.check(s, now_s, sensor) != Reject::kNone) return std::nullopt;
  imu_in_.latency_us.add(static_cast<double>(now_s - s.t_meas_ns) * 1e-3);
  // After a step back of the wall clock the stamps are earlier by the step: the estimator's time
  // base moves back with them (t = t_meas - (t_start - steps)), so that its time keeps running.
  const est::ImuMeasurement imu = to_est(s, TimeBase{session_->t_start_ns - clock_.total_ns()});
  const auto estimate = tracker_->feed_imu(imu);
  if (tracker_->lagged()) {
    fed_.push_back({imu.t, s.t_meas_ns, source_ts_ns});
    // Bounded without a fix too (the smoother gives nothing then): no state is older than its window.
    const est::FixedLagOptions& lag = tracker_->options().fixed_lag;
    while (fed_.back().t - fed_.front().t > lag.lag_s + lag.window_s + 2.0) fed_.pop_front();
    collect_lagged();
  }
  if (!estimate) return std::nullopt;
  armtrack_msg_ArmState out = to_msg(*estimate);
  if (note_non_finite(out, "causal")) {
    // Inputs are range-checked, so this should not happen; if it does, nothing non-finite goes on
    // the bus, and the tracker starts again from the next samples as at a session's start.
    end_tracker();
    make_tracker();
    return std::nullopt;
  }
  set_text(out.patient_id, patient_);
  set_text(out.session_id, session_->session_id);
  out.sequence_number = sequence_++;
  out.t_meas_ns = s.t_meas_ns;
  out.t_input_source_ns = source_ts_ns;
  // ARM_VISION_USED: a detection was fused within the last two frame periods (IDL: "within the
  // last frame period", with one period of slack for the camera latency).
  const double frame_s = 1.0 / qos::profile(qos::Stream::kDetection).nominal_rate_hz;
  if (static_cast<double>(now_ns - last_fused_wall_ns_) <= 2.0 * frame_s * 1e9)
    out.flags |= armtrack_msg_ARM_VISION_USED;
  if (!vision_ok(now_ns)) {
    // Vision missing: the estimate is the inertial prediction, its covariance growing (eq. 17).
    out.flags =
        (out.flags & ~static_cast<uint32_t>(armtrack_msg_ARM_VISION_USED)) | armtrack_msg_ARM_INERTIAL_ONLY;
    if (out.method != armtrack_msg_METHOD_DETERMINISTIC) out.method = armtrack_msg_METHOD_INERTIAL;
  }
  if (out.flags & armtrack_msg_ARM_INERTIAL_ONLY) ++inertial_only_states_;
  if (session_->playback) out.flags |= armtrack_msg_ARM_PLAYBACK;
  return out;
}

bool PatientFusion::note_non_finite(const armtrack_msg_ArmState& s, const char* track) {
  if (finite(s.p_wrist_W) && finite(s.p_elbow_W) && finite(s.p_shoulder_W) &&
      std::isfinite(s.elbow_flexion_deg) && std::isfinite(s.shoulder_elevation_deg))
    return false;
  ++estimates_dropped_;
  if ((estimates_dropped_ & (estimates_dropped_ - 1)) == 0)
    std::fprintf(stderr,
                 "fusion: patient %s: the %s estimate was not a finite number and was not published; the "
                 "tracker starts again (%llu so far)\n",
                 patient_.c_str(), track, static_cast<unsigned long long>(estimates_dropped_));
  return true;
}

void PatientFusion::note_clock(int64_t now_ns) {
  const int64_t back = clock_.step(now_ns);
  if (back == 0) return;
  imu_gate_.rebase(back);
  det_gate_.rebase(back);
  // Durations measured on the wall clock stay what they were.
  for (int64_t* t : {&last_imu_wall_ns_, &last_det_wall_ns_, &last_fused_wall_ns_})
    if (*t > 0) *t -= back;
  std::fprintf(stderr,
               "fusion: patient %s: the wall clock stepped back %.3f s; samples after it are kept, the "
               "estimate's time runs on\n",
               patient_.c_str(), static_cast<double>(back) * 1e-9);
}

void PatientFusion::on_detection(const armtrack_msg_Detection& d, int64_t now_ns) {
  note_clock(now_ns);
  ++det_in_.samples;
  det_in_.rate.tick();
  if (!session_) {
    ++no_session_dropped_;
    return;
  }
  const int64_t now_s = session_clock(now_ns);
  if (det_gate_.check(d, now_s) != Reject::kNone) return;
  // Vision back after a long outage: the inertial prediction has drifted beyond the gate, so the
  // tracker starts again from the new pixels (as at the session start) instead of rejecting them
  // until its own re-initialisation. States keep their sequence; the gap is in the flags.
  const double missing_s = static_cast<double>(now_ns - last_det_wall_ns_) * 1e-9;
  if (last_det_wall_ns_ > 0 && options_.reacquire_after_s > 0 && missing_s > options_.reacquire_after_s) {
    end_tracker();
    make_tracker();
    ++reacquisitions_;
  }
  last_det_wall_ns_ = now_ns;
  det_in_.latency_us.add(static_cast<double>(now_s - d.t_exposure_ns) * 1e-3);
  const long fused_before = tracker_->stats().fused;
  tracker_->feed_detection(to_est(d, TimeBase{session_->t_start_ns - clock_.total_ns()}));
  // A late detection is fused during re-propagation, not at an IMU sample: remember when it was.
  if (tracker_->stats().fused > fused_before) last_fused_wall_ns_ = now_ns;
}

void PatientFusion::on_published(const armtrack_msg_ArmState& s, int64_t publish_ns) {
  ++arm_out_.samples;
  arm_out_.rate.tick();
  arm_out_.latency_us.add(static_cast<double>(session_clock(publish_ns) - s.t_meas_ns) * 1e-3);
}

namespace {
void apply(StreamStats& st, const ReaderStatus& r) {
  st.deadline_missed = r.deadline_missed;
  st.alive = r.alive_writers > 0;
  st.matched = r.matched;
  st.samples_lost = r.lost;
}
}  // namespace

void PatientFusion::set_imu_status(const ReaderStatus& st) { apply(imu_in_, st); }
void PatientFusion::set_detection_status(const ReaderStatus& st) {
  apply(det_in_, st);
  vision_alive_ = st.alive_writers > 0;
}

bool PatientFusion::vision_ok(int64_t now_ns) const {
  return vision_alive_ && last_det_wall_ns_ > 0 &&
         static_cast<double>(now_ns - last_det_wall_ns_) <= options_.vision_timeout_s * 1e9;
}

bool PatientFusion::imu_ok(int64_t now_ns) const {
  return last_imu_wall_ns_ > 0 &&
         static_cast<double>(now_ns - last_imu_wall_ns_) <= options_.imu_timeout_s * 1e9;
}

std::vector<armtrack_msg_NodeHealth> PatientFusion::health(const std::string& node, int64_t now_ns) {
  const bool open_now = session_.has_value();
  const bool paused = open_now && session_->paused;
  std::vector<armtrack_msg_NodeHealth> out;
  imu_in_.samples_rejected = imu_gate_.counts().total();
  det_in_.samples_rejected = det_gate_.counts().total();
  const bool imu_missing = open_now && !paused && !imu_ok(now_ns);
  const bool vision_missing = open_now && !paused && !vision_ok(now_ns);
  std::string imu_status = !open_now     ? "waiting for a session"
                           : imu_missing ? "IMU missing: no arm state"
                                         : "ok";
  if (imu_gate_.counts().total() > 0) imu_status += "; rejected: " + imu_gate_.counts().summary();
  if (sessions_refused_ > 0) imu_status += "; " + last_refusal_;
  if (clock_.steps() > 0) imu_status += "; " + clock_.summary();
  std::string det_status = !open_now        ? "waiting for a session"
                           : vision_missing ? "vision missing: inertial only"
                                            : "ok";
  if (det_gate_.counts().total() > 0) det_status += "; rejected: " + det_gate_.counts().summary();
  char arm_status[192];
  std::snprintf(arm_status, sizeof arm_status, "%s; %llu states, %llu inertial-only, %llu reacquisitions%s",
                !open_now        ? "no session"
                : imu_missing    ? "no IMU"
                : vision_missing ? "inertial only"
                                 : "fused",
                static_cast<unsigned long long>(arm_out_.samples),
                static_cast<unsigned long long>(inertial_only_states_),
                static_cast<unsigned long long>(reacquisitions_),
                estimates_dropped_ ? ("; " + std::to_string(estimates_dropped_) +
                                      " non-finite estimates dropped, the tracker restarted")
                                         .c_str()
                                   : "");
  out.push_back(
      make_health(node, qos::profile(qos::Stream::kImu).topic, patient_, true, imu_in_, now_ns,
                  (imu_missing ? kAlarmInputMissing : 0u) | (imu_gate_.counts().total() ? kAlarmErrors : 0u),
                  imu_status));
  out.push_back(make_health(node, qos::profile(qos::Stream::kDetection).topic, patient_, true, det_in_,
                            now_ns, vision_missing ? kAlarmInputMissing : 0u, det_status));
  arm_out_.alive = open_now && !imu_missing;
  out.push_back(make_health(node, qos::profile(qos::Stream::kArmState).topic, patient_, false, arm_out_,
                            now_ns, imu_missing ? kAlarmInputMissing : 0u, arm_status));
  return out;
}

}  // namespace armtrack::live
