// armtrack-recorder [--db FILE] [--patient CODE | --all] [--commit-ms N] [--queue N] [--cache-mib N]
// Records every armtrack topic of one patient partition (or all patients') into the session store.
// A session opens with its SessionInfo (transient-local: a late recorder still gets it), closes
// with SESSION_CLOSED or when its writers leave; samples of unknown sessions are counted, not stored.
// Any participant may publish into a partition: IMU samples and detections pass the fusion node's
// input gate first (live::InputGate, without its age limit: late and backfilled samples are kept),
// and those it refuses (not finite, another sensor than SessionInfo's, out of order, from the
// future) are not stored but counted, by reason, in the recorder's log.
#include <armtrack/dds/clock.hpp>
#include <armtrack/live/input_gate.hpp>
#include <armtrack/live/session.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/store/session_writer.hpp>
#include <armtrack/version.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <type_traits>

#include "convert.hpp"

namespace {
using namespace armtrack;

struct Args {
  std::string db;       ///< store file ("" = per-user default)
  std::string patient;  ///< one patient's partition; "" with all = every patient
  bool all = false;
  int commit_ms = 100;         ///< commit interval, ms
  std::size_t queue = 200000;  ///< samples held in memory at most
  int cache_mib = 0;           ///< SQLite page cache bound; 0 = by partition (store::OpenOptions)
};

constexpr const char* kUsage =
    "usage: armtrack-recorder [--db FILE] (--patient CODE | --all) [--commit-ms N] [--queue N]\n"
    "                         [--cache-mib N]   SQLite page cache, MiB (default 8; 64 with --all)\n";

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    const bool has = i + 1 < argc;
    if (s == "--db" && has)
      a.db = argv[++i];
    else if (s == "--patient" && has)
      a.patient = argv[++i];
    else if (s == "--all")
      a.all = true;
    else if ((s == "--commit-ms" || s == "--queue" || s == "--cache-mib") && has) {
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || v <= 0)
        return std::fprintf(stderr, "armtrack-recorder: %s expected a positive whole number, got '%s'\n",
                            s.c_str(), argv[i]),
               false;
      if ((s == "--commit-ms" || s == "--cache-mib") && v > 1000000)
        return std::fprintf(stderr, "armtrack-recorder: %s expected at most 1000000, got '%s'\n", s.c_str(),
                            argv[i]),
               false;
      if (s == "--commit-ms")
        a.commit_ms = static_cast<int>(v);
      else if (s == "--cache-mib")
        a.cache_mib = static_cast<int>(v);
      else
        a.queue = static_cast<decltype(a.queue)>(v);
    } else
      return std::fprintf(stderr, "armtrack-recorder: unexpected '%s'\n%s", argv[i], kUsage), false;
  }
  if (a.all == !a.patient.empty())
    return std::fprintf(stderr, "armtrack-recorder: give --patient CODE or --all\n%s", kUsage), false;
  if (!a.all && !qos::valid_patient_code(a.patient))
    return std::fprintf(stderr, "armtrack-recorder: --patient expected [A-Za-z0-9_-]{1,64}, got '%s'\n",
                        a.patient.c_str()),
           false;
  return true;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The readers of every topic and what was taken from them.
class Recorder {
 public:
  Recorder(const Args& a, store::SessionWriter& w)
      : writer_(w),
        sub_(participant_,
             qos::partition_qos(a.all ? qos::kAllPatientsPartition : qos::patient_partition(a.patient))),
        t_info_(qos::make_topic<armtrack_msg_SessionInfo>(participant_)),
        t_imu_(qos::make_topic<armtrack_msg_ImuSample>(participant_)),
        t_det_(qos::make_topic<armtrack_msg_Detection>(participant_)),
        t_arm_(qos::make_topic<armtrack_msg_ArmState>(participant_)),
        t_lagged_(qos::make_topic<armtrack_msg_ArmState>(participant_, qos::Stream::kArmStateLagged)),
        t_health_(qos::make_topic<armtrack_msg_NodeHealth>(participant_)),
        r_info_(qos::make_reader(sub_, t_info_)),
        r_imu_(qos::make_reader(sub_, t_imu_)),
        r_det_(qos::make_reader(sub_, t_det_)),
        r_arm_(qos::make_reader(sub_, t_arm_)),
        r_lagged_(qos::make_reader(sub_, t_lagged_, qos::Stream::kArmStateLagged)),
        r_health_(qos::make_reader(sub_, t_health_)) {}

  void poll() {
    take_sessions();
    take(r_imu_, imu_);
    take(r_det_, det_);
    take(r_arm_, arm_);
    take(r_lagged_, lagged_, true);
    take_health();
  }
  std::uint64_t unknown() const { return unknown_; }
  /// What the input gates refused, over all sessions ("not finite 3, wrong sensor 2"), "" when none.
  std::string refused() const {
    live::RejectCounts all;
    for (const auto& [key, g] : gates_)
      for (const auto* gate : {&g.imu, &g.det})
        for (size_t r = 0; r < all.by_reason.size(); ++r) all.by_reason[r] += gate->counts().by_reason[r];
    return all.summary();
  }

 private:
  void take_sessions() {
    std::vector<dds::Sample<armtrack_msg_SessionInfo>> got;
    while (r_info_.take(got, 16) > 0) {
      for (const auto& s : got) {
        const bool gone = !s.info.valid_data || s.info.instance_state != DDS_IST_ALIVE;
        if (!gone && s.data.state == armtrack_msg_SESSION_OPEN) {
          const auto key = writer_.open_session(recorder::to_meta(s.data));
          open_by_patient_[s.data.patient_id] = key;
          if (!gates_.count(key)) gates_.emplace(key, Gates{s.data});
          std::printf("recording session %s of patient %s (key %lld)\n", s.data.session_id, s.data.patient_id,
                      static_cast<long long>(key));
        } else if (auto key = writer_.find_open(s.data.patient_id, s.data.session_id)) {
          // SESSION_CLOSED, disposed, or its writers left: the session ends.
          const std::int64_t t_end = !gone && s.data.t_end_ns > 0 ? s.data.t_end_ns : now_ns();
          writer_.close_session(*key, t_end);
          open_by_patient_.erase(s.data.patient_id);
          std::printf("session %s of patient %s closed (%s)\n", s.data.session_id, s.data.patient_id,
                      gone ? "its writers left" : "SESSION_CLOSED");
        }
      }
      got.clear();
    }
  }

  // lagged: ArmStates of the fixed-lag track, into the session's store track "lagged".
  template <class T>
  void take(dds::Reader<T>& reader, std::vector<dds::Sample<T>>& got, bool lagged = false) {
    while (reader.take(got, 256) > 0) {
      const std::int64_t t_recv = now_ns();
      for (const auto& s : got) {
        if (!s.info.valid_data) continue;
        auto key = writer_.find_open(s.data.patient_id, s.data.session_id);
        if (!key) {
          ++unknown_;
          continue;
        }
        if (!admit(*key, s.data, t_recv)) continue;  // refused by the gate, counted there
        // A full queue: counted as dropped.
        if constexpr (std::is_same_v<T, armtrack_msg_ArmState>) {
          if (lagged) {
            writer_.append_lagged(*key, recorder::to_record(s.data, t_recv), s.data.lag_s);
            continue;
          }
        }
        writer_.append(*key, recorder::to_record(s.data, t_recv));
      }
      got.clear();
    }
  }

  // The gates of one session: its IMU stream (SessionInfo's sensor) and its detections.
  struct Gates {
    explicit Gates(const armtrack_msg_SessionInfo& info) : session(info), imu(options()), det(options()) {}
    static live::GateOptions options() {
      live::GateOptions o;
      o.max_age_s = 1e9;     // no age limit: a recorder behind, or a backfill, still stores them
      o.max_future_s = 5.0;  // clocks of two machines may differ a little
      return o;
    }
    armtrack_msg_SessionInfo session;
    live::InputGate imu, det;
  };
  // The wall clock stepping back (NTP): the gates' order checks continue from the stepped time, so
  // the samples after it are stored (at their own stamps, which overlap the step's last seconds).
  void note_clock(std::int64_t t_recv) {
    const std::int64_t back = clock_.step(t_recv);
    if (back == 0) return;
    for (auto& [key, g] : gates_) g.imu.rebase(back), g.det.rebase(back);
    std::printf(
        "the wall clock stepped back %.3f s: recording goes on, samples after the step keep their own "
        "times\n",
        static_cast<double>(back) * 1e-9);
    std::fflush(stdout);
  }
  bool admit(store::SessionKey key, const armtrack_msg_ImuSample& s, std::int64_t t_recv) {
    note_clock(t_recv);
    auto it = gates_.find(key);
    if (it == gates_.end()) return true;
    Gates& g = it->second;
    return g.imu.check(s, live::session_clock_ns(g.session, t_recv), g.session.imu_sensor_id) ==
           live::Reject::kNone;
  }
  bool admit(store::SessionKey key, const armtrack_msg_Detection& d, std::int64_t t_recv) {
    note_clock(t_recv);
    auto it = gates_.find(key);
    if (it == gates_.end()) return true;
    return it->second.det.check(d, live::session_clock_ns(it->second.session, t_recv)) == live::Reject::kNone;
  }
  bool admit(store::SessionKey, const armtrack_msg_ArmState&, std::int64_t) { return true; }

  void take_health() {
    std::vector<dds::Sample<armtrack_msg_NodeHealth>> got;
    while (r_health_.take(got, 64) > 0) {
      const std::int64_t t_recv = now_ns();
      for (const auto& s : got) {
        auto it = open_by_patient_.find(s.data.patient_id);
        if (s.info.valid_data && it != open_by_patient_.end())
          writer_.append(it->second, recorder::to_record(s.data, t_recv));
      }
      got.clear();
    }
  }

  store::SessionWriter& writer_;
  dds::Participant participant_;
  dds::Subscriber sub_;
  dds::Topic<armtrack_msg_SessionInfo> t_info_;
  dds::Topic<armtrack_msg_ImuSample> t_imu_;
  dds::Topic<armtrack_msg_Detection> t_det_;
  dds::Topic<armtrack_msg_ArmState> t_arm_;
  dds::Topic<armtrack_msg_ArmState> t_lagged_;  // the fixed-lag track (issue #16)
  dds::Topic<armtrack_msg_NodeHealth> t_health_;
  dds::Reader<armtrack_msg_SessionInfo> r_info_;
  dds::Reader<armtrack_msg_ImuSample> r_imu_;
  dds::Reader<armtrack_msg_Detection> r_det_;
  dds::Reader<armtrack_msg_ArmState> r_arm_;
  dds::Reader<armtrack_msg_ArmState> r_lagged_;
  dds::Reader<armtrack_msg_NodeHealth> r_health_;
  std::vector<dds::Sample<armtrack_msg_ImuSample>> imu_;
  std::vector<dds::Sample<armtrack_msg_Detection>> det_;
  std::vector<dds::Sample<armtrack_msg_ArmState>> arm_, lagged_;
  std::map<std::string, store::SessionKey> open_by_patient_;
  std::uint64_t unknown_ = 0;
  std::map<store::SessionKey, Gates> gates_;
  live::ClockStepDetector clock_;
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (argc > 1 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")))
    return std::printf("%s", kUsage), 0;
  if (!parse(argc, argv, a)) return 2;
  live::install_stop_handler();
  try {
    store::WriterOptions wo;
    wo.commit_interval = std::chrono::milliseconds(a.commit_ms);
    wo.queue_capacity = a.queue;
    // One patient's recorder (at home) needs a small page cache; every patient's (a hospital) more.
    wo.open.cache_mib = a.cache_mib > 0 ? a.cache_mib
                        : a.all         ? store::OpenOptions::kManyPatientsCacheMib
                                        : store::OpenOptions::kHomeCacheMib;
    const auto path = a.db.empty() ? store::default_db_path() : std::filesystem::path(a.db);
    store::SessionWriter writer(path, wo);
    std::printf(
        "armtrack-recorder %s: db %s, partition %s, commit every %d ms, queue %zu samples "
        "(when full: newest dropped and counted), page cache %d MiB\n",
        kVersion, path.c_str(),
        a.all ? qos::kAllPatientsPartition : qos::patient_partition(a.patient).c_str(), a.commit_ms, a.queue,
        wo.open.cache_mib);
    if (writer.recovered_sessions() > 0)
      std::printf("marked %d session(s) left open by a previous recorder as interrupted\n",
                  writer.recovered_sessions());
    std::fflush(stdout);
    Recorder rec(a, writer);
    auto last_report = std::chrono::steady_clock::now();
    bool failing = false;
    while (!live::stop_requested()) {
      rec.poll();
      // A full disk or an unwritable file is not the end: the writer retries, and says when it works.
      if (const std::string error = writer.error(); !error.empty() != failing) {
        failing = !failing;
        if (failing)
          std::fprintf(stderr, "armtrack-recorder: %s\n", error.c_str());
        else
          std::fprintf(stderr,
                       "armtrack-recorder: the store can be written again; recording goes on (%llu samples "
                       "dropped so far)\n",
                       static_cast<unsigned long long>(writer.stats().dropped));
        std::fflush(stderr);
      }
      if (std::chrono::steady_clock::now() - last_report > std::chrono::seconds(10)) {
        const auto st = writer.stats();
        const std::string refused = rec.refused();
        std::printf(
            "committed %llu samples, dropped %llu, not in an open session %llu, refused %s, commit "
            "latency max %.1f ms\n",
            static_cast<unsigned long long>(st.committed), static_cast<unsigned long long>(st.dropped),
            static_cast<unsigned long long>(rec.unknown()), refused.empty() ? "none" : refused.c_str(),
            st.max_commit_latency_ms);
        std::fflush(stdout);
        last_report = std::chrono::steady_clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    writer.flush();
    const auto st = writer.stats();
    const std::string refused = rec.refused();
    std::printf("stopped: committed %llu samples, dropped %llu, refused %s\n",
                static_cast<unsigned long long>(st.committed), static_cast<unsigned long long>(st.dropped),
                refused.empty() ? "none" : refused.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-recorder: %s\n", e.what());
    return 1;
  }
  return 0;
}
