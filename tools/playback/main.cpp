// armtrack playback DB --session ID [--rate R | --max] [--from T --to T] [--loop]
//                   [--topics imu,detection,armstate] [--partition NAME] [--track NAME]
// Republishes a recorded session with its original spacing scaled by the rate and its original
// measurement times, flagged as playback in SessionInfo, into playback.PATIENT unless told
// otherwise. Space or p pauses/resumes (announced in SessionInfo.paused), q stops.
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <termios.h>
#include <unistd.h>
#include <armtrack/live/convert.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/version.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "timeline.hpp"

namespace {
using namespace armtrack;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string db, session, partition, track, topics = "imu,detection";
  double rate = 1.0;                     ///< playback speed; ignored with --max
  bool max = false;                      ///< as fast as possible
  bool loop = false;                     ///< start again at the end (times shifted so they keep increasing)
  double from_s = -1e300, to_s = 1e300;  ///< window, s from the session start
};

constexpr const char* kUsage =
    "usage: armtrack playback DB --session ID [--rate R | --max] [--from T --to T] [--loop]\n"
    "       [--topics imu,detection,armstate] [--partition NAME] [--track NAME]\n"
    "  keys while playing: space or p = pause/resume, q = stop\n";

/// The number after `flag`, or false with a message naming what was expected.
bool number(const char* flag, const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  if (end != text && *end == '\0' && std::isfinite(out)) return true;
  std::fprintf(stderr, "armtrack playback: %s expected a number (seconds or a rate), got '%s'\n", flag, text);
  return false;
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    const bool has = i + 1 < argc;
    if (s == "--session" && has)
      a.session = argv[++i];
    else if (s == "--rate" && has) {
      if (!number("--rate", argv[++i], a.rate)) return false;
    } else if (s == "--max")
      a.max = true;
    else if (s == "--from" && has) {
      if (!number("--from", argv[++i], a.from_s)) return false;
    } else if (s == "--to" && has) {
      if (!number("--to", argv[++i], a.to_s)) return false;
    } else if (s == "--loop")
      a.loop = true;
    else if (s == "--topics" && has)
      a.topics = argv[++i];
    else if (s == "--partition" && has)
      a.partition = argv[++i];
    else if (s == "--track" && has)
      a.track = argv[++i];
    else if (s[0] != '-' && a.db.empty())
      a.db = s;
    else
      return std::fprintf(stderr, "armtrack playback: unexpected '%s'\n%s", argv[i], kUsage), false;
  }
  if (a.db.empty() || a.session.empty())
    return std::fprintf(stderr, "armtrack playback: DB and --session ID are required\n%s", kUsage), false;
  if (!(a.rate > 0.0))
    return std::fprintf(stderr, "armtrack playback: --rate expected > 0, got %g\n", a.rate), false;
  return true;
}

// The terminal in single-key mode while playing (restored by the destructor).
struct RawTerminal {
  termios saved{};
  bool active = false;
  RawTerminal() {
    if (!::isatty(STDIN_FILENO) || ::tcgetattr(STDIN_FILENO, &saved) != 0) return;
    termios raw = saved;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    active = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved);
  }
  int key() const {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    char c = 0;
    if (::poll(&p, 1, 0) > 0 && ::read(STDIN_FILENO, &c, 1) == 1) return c;
    return -1;
  }
};

/// Wake-ups on time: no timer slack (default 50 us) and, where allowed (root or CAP_SYS_NICE), a
/// low real-time priority for this thread, so that a busy machine does not delay a due sample by
/// a scheduler slice. Says what it could not get; playback works either way.
void precise_timing() {
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  sched_param p{};
  p.sched_priority = 1;
  if (::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p) != 0)
    std::fprintf(stderr,
                 "armtrack playback: no real-time priority (needs root or CAP_SYS_NICE): timing may "
                 "suffer on a busy machine\n");
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Bus {
  dds::Participant participant;
  dds::Publisher pub;
  dds::Topic<armtrack_msg_SessionInfo> t_info;
  dds::Topic<armtrack_msg_ImuSample> t_imu;
  dds::Topic<armtrack_msg_Detection> t_det;
  dds::Topic<armtrack_msg_ArmState> t_arm, t_lagged;
  dds::Writer<armtrack_msg_SessionInfo> w_info;
  dds::Writer<armtrack_msg_ImuSample> w_imu;
  dds::Writer<armtrack_msg_Detection> w_det;
  dds::Writer<armtrack_msg_ArmState> w_arm, w_lagged;
  explicit Bus(const std::string& partition)
      : pub(participant, qos::partition_qos(partition)),
        t_info(qos::make_topic<armtrack_msg_SessionInfo>(participant)),
        t_imu(qos::make_topic<armtrack_msg_ImuSample>(participant)),
        t_det(qos::make_topic<armtrack_msg_Detection>(participant)),
        t_arm(qos::make_topic<armtrack_msg_ArmState>(participant)),
        t_lagged(qos::make_topic<armtrack_msg_ArmState>(participant, qos::Stream::kArmStateLagged)),
        w_info(qos::make_writer(pub, t_info)),
        w_imu(qos::make_writer(pub, t_imu)),
        w_det(qos::make_writer(pub, t_det)),
        w_arm(qos::make_writer(pub, t_arm)),
        w_lagged(qos::make_writer(pub, t_lagged, qos::Stream::kArmStateLagged)) {}
  void publish(const playback::Message& m) {
    if (auto* i = std::get_if<armtrack_msg_ImuSample>(&m)) w_imu.write(*i);
    if (auto* d = std::get_if<armtrack_msg_Detection>(&m)) w_det.write(*d);
    if (auto* a = std::get_if<armtrack_msg_ArmState>(&m))
      (a->track == armtrack_msg_TRACK_LAGGED ? w_lagged : w_arm).write(*a);  // each track on its topic
  }
};

armtrack_msg_SessionInfo session_info(const store::SessionData& d, double rate) {
  const auto& m = d.session.meta;
  armtrack_msg_SessionInfo s{};
  live::set_text(s.patient_id, m.patient_id);
  live::set_text(s.session_id, m.session_id);
  s.state = armtrack_msg_SESSION_OPEN;
  s.t_start_ns = m.t_start_ns;
  s.subject = live::to_msg(m.subject);
  s.camera = live::to_msg(m.camera, m.camera_id);
  s.imu_sensor_id = m.imu_sensor_id;
  live::set_text(s.software_version, kVersion);
  live::set_text(s.pattern, m.pattern);
  s.playback = true;
  s.playback_rate = rate;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (argc > 1 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")))
    return std::printf("%s", kUsage), 0;
  if (!parse(argc, argv, a)) return 2;
  live::install_stop_handler();
  try {
    store::OpenOptions oo;
    oo.create = false;
    store::Database db(a.db, oo);
    auto row = db.find_session(a.session);
    if (!row)
      return std::fprintf(stderr, "armtrack playback: no session '%s' in %s\n", a.session.c_str(),
                          a.db.c_str()),
             1;
    const auto data = store::load_session(db, row->key, a.track);
    playback::TimelineOptions to;
    to.imu = a.topics.find("imu") != std::string::npos;
    to.detections = a.topics.find("detection") != std::string::npos;
    to.arm_states = a.topics.find("armstate") != std::string::npos;
    if (data.track == "lagged") {
      const auto t = db.track(row->key, "lagged");
      const auto at = t ? t->settings.find("lag_s=") : std::string::npos;
      to.lag_s = at != std::string::npos ? std::atof(t->settings.c_str() + at + 6) : 0.0;
    }
    if (a.from_s > -1e299) to.from_ns = data.t0_ns + static_cast<std::int64_t>(a.from_s * 1e9);
    if (a.to_s < 1e299) to.to_ns = data.t0_ns + static_cast<std::int64_t>(a.to_s * 1e9);
    auto events = playback::make_timeline(data, to);
    if (events.empty()) return std::fprintf(stderr, "armtrack playback: nothing to play in that window\n"), 1;
    const std::string partition =
        a.partition.empty() ? qos::playback_partition(data.session.meta.patient_id) : a.partition;
    Bus bus(partition);
    const double rate = a.max ? 0.0 : a.rate;
    auto info = session_info(data, rate);
    std::printf("armtrack playback %s: session %s of patient %s, %zu samples (%s), %s, partition %s%s\n",
                kVersion, data.session.meta.session_id.c_str(), data.session.meta.patient_id.c_str(),
                events.size(), a.topics.c_str(),
                a.max ? "as fast as possible" : ("rate " + std::to_string(a.rate)).c_str(), partition.c_str(),
                a.loop ? ", looping" : "");
    RawTerminal term;
    if (term.active) std::printf("space/p: pause or resume, q: stop\n");
    std::fflush(stdout);
    const std::int64_t first = events.front().t_schedule_ns;
    const std::int64_t span = events.back().t_schedule_ns - first + 10'000'000;
    // Recorded time the player is at = first + (now - start) * rate; offset = recorded - wall.
    auto start = Clock::now();
    const auto publish_info = [&](std::int64_t recorded_now) {
      info.playback_clock_offset_ns = a.max ? 0 : recorded_now - wall_ns();
      bus.w_info.write(info);
    };
    publish_info(first);
    precise_timing();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let late subscribers match
    start = Clock::now();
    std::uint64_t sent = 0;
    std::vector<double> spacing_err_us;
    Clock::time_point prev_sent{};
    std::int64_t prev_schedule = 0;
    bool resumed_since_last = false;
    for (int loop = 0; !live::stop_requested(); ++loop) {
      const std::int64_t loop_shift = static_cast<std::int64_t>(loop) * span;
      for (auto& e : events) {
        const auto k = term.key();
        if (k == 'q') live::request_stop();
        if (k == ' ' || k == 'p') {
          const auto paused_at = Clock::now();
          info.paused = true;
          publish_info(e.t_schedule_ns + loop_shift);
          std::printf("paused\n");
          std::fflush(stdout);
          int c = -1;
          while (!live::stop_requested() && c != ' ' && c != 'p' && c != 'q') {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            c = term.key();
          }
          if (c == 'q') live::request_stop();
          start += Clock::now() - paused_at;  // the pause does not count as playing time
          resumed_since_last = true;
          info.paused = false;
          publish_info(e.t_schedule_ns + loop_shift);
          std::printf("resumed\n");
          std::fflush(stdout);
        }
        if (live::stop_requested()) break;
        if (!a.max) {
          const auto due = start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                       static_cast<double>(e.t_schedule_ns - first + loop_shift) / a.rate));
          // Sleep to ~0.5 ms before, then spin: inter-sample timing within well under 1 ms.
          std::this_thread::sleep_until(due - std::chrono::microseconds(500));
          while (Clock::now() < due) {
          }
        }
        auto msg = e.msg;
        if (loop_shift) playback::shift(msg, loop_shift);
        if (!a.max) {
          // Timing error of this sample's spacing from the previous one against the recording.
          const auto now = Clock::now();
          if (sent > 0 && !resumed_since_last) {
            const double want = static_cast<double>(e.t_schedule_ns - prev_schedule) / a.rate;
            spacing_err_us.push_back(
                std::abs(std::chrono::duration<double, std::nano>(now - prev_sent).count() - want) * 1e-3);
          }
          prev_sent = now;
          prev_schedule = e.t_schedule_ns;
          resumed_since_last = false;
        }
        bus.publish(msg);
        ++sent;
      }
      if (!a.loop) break;
    }
    info.state = armtrack_msg_SESSION_CLOSED;
    info.t_end_ns = wall_ns();
    bus.w_info.write(info);
    std::printf("played %llu samples in %.2f s\n", static_cast<unsigned long long>(sent),
                std::chrono::duration<double>(Clock::now() - start).count());
    if (!spacing_err_us.empty()) {
      std::sort(spacing_err_us.begin(), spacing_err_us.end());
      const auto at = [&](double q) {
        return spacing_err_us[static_cast<std::size_t>(q * static_cast<double>(spacing_err_us.size() - 1))];
      };
      std::printf(
          "inter-sample timing vs the recording (scaled by the rate): p50 %.0f us, p99 %.0f us, "
          "max %.0f us (target p99 <= 1000 us)\n",
          at(0.5), at(0.99), spacing_err_us.back());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack playback: %s\n", e.what());
    return 1;
  }
  return 0;
}
