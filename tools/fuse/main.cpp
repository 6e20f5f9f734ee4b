// armtrack fuse SESSION_DIR [--method deterministic|inertial|ekf|ekf-lm] [--smooth | --lag S]
//               [--orientation gyro-aided|as-measured] [-o states.csv]
// Fuses a session folder offline (paper section 6 and beyond) into states.csv.
#include <armtrack/estimator/batch.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/version.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace {
using namespace armtrack;

constexpr const char* kUsage =
    "usage: armtrack fuse SESSION_DIR [--method deterministic|inertial|ekf|ekf-lm] [--smooth | --lag S]\n"
    "                     [--orientation gyro-aided|as-measured] [-o states.csv]\n"
    "  --method       fusion method; default ekf-lm for a forearm IMU, deterministic for an upper-arm IMU\n"
    "  --smooth       offline smoother over the whole session (batch MAP; not deterministic)\n"
    "  --lag S        the fixed-lag track instead: each state from the data up to S seconds after it,\n"
    "                 as the fusion node publishes it live (0.5 there); not with --smooth or deterministic\n"
    "  --orientation  gyro-aided (default): the sensor's orientation filtered with its gyro rates, both\n"
    "                 directions with --smooth; as-measured: the orientation columns used as they are\n"
    "  -o FILE        output states.csv (default SESSION_DIR/states.csv)\n";

struct Args {
  std::filesystem::path session;
  std::optional<est::Method> method;
  bool smooth = false;
  std::optional<double> lag_s;
  bool gyro_aided = true;
  std::optional<std::filesystem::path> output;
};

std::optional<est::Method> parse_method(std::string_view name) {
  if (name == "deterministic") return est::Method::kDeterministic;
  if (name == "inertial") return est::Method::kInertial;
  if (name == "ekf") return est::Method::kEkf;
  if (name == "ekf-lm") return est::Method::kEkfLm;
  return std::nullopt;
}

const char* method_name(est::Method m) {
  switch (m) {
    case est::Method::kDeterministic:
      return "deterministic";
    case est::Method::kInertial:
      return "inertial";
    case est::Method::kEkf:
      return "ekf";
    case est::Method::kEkfLm:
      return "ekf-lm";
  }
  return "?";
}

// --lag's value: seconds >= 0 (at most a minute: the window must hold L), or nullopt after saying why.
std::optional<double> parse_lag(const char* text) {
  double v = 0.0;
  const std::string_view t = text ? text : "";
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  const bool number = text && ec == std::errc() && end == t.data() + t.size() && std::isfinite(v) && v >= 0.0;
  if (number && v <= 60.0) return v;
  std::fprintf(stderr, "armtrack fuse: --lag: expected seconds \u2265 0, got '%s'%s\n",
               text ? text : "nothing", number ? " (more than 60 s: the smoother's window holds L)" : "");
  return std::nullopt;
}

// Returns nullopt (after printing why) when the command line is not usable.
std::optional<Args> parse_args(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--method") {
      if (!has_value)
        return std::fprintf(stderr, "armtrack fuse: --method needs a value\n%s", kUsage), std::nullopt;
      args.method = parse_method(argv[++i]);
      if (!args.method) {
        std::fprintf(stderr,
                     "armtrack fuse: --method: expected deterministic, inertial, ekf or ekf-lm, got '%s'\n",
                     argv[i]);
        return std::nullopt;
      }
    } else if (a == "--smooth") {
      args.smooth = true;
    } else if (a == "--lag") {
      args.lag_s = parse_lag(has_value ? argv[++i] : nullptr);
      if (!args.lag_s) return std::nullopt;
    } else if (a == "--orientation") {
      const std::string_view v = has_value ? std::string_view(argv[i + 1]) : std::string_view();
      if (v != "gyro-aided" && v != "as-measured") {
        std::fprintf(stderr, "armtrack fuse: --orientation: expected gyro-aided or as-measured, got '%s'\n",
                     has_value ? argv[i + 1] : "nothing");
        return std::nullopt;
      }
      args.gyro_aided = v == "gyro-aided";
      ++i;
    } else if (a == "-o" || a == "--output") {
      if (!has_value)
        return std::fprintf(stderr, "armtrack fuse: %s needs a file name\n", argv[i]), std::nullopt;
      args.output = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "armtrack fuse: unknown option '%s'\n%s", argv[i], kUsage);
      return std::nullopt;
    } else if (args.session.empty()) {
      args.session = argv[i];
    } else {
      std::fprintf(stderr, "armtrack fuse: expected one SESSION_DIR, got a second one '%s'\n", argv[i]);
      return std::nullopt;
    }
  }
  if (args.session.empty()) {
    std::fprintf(stderr, "armtrack fuse: expected a SESSION_DIR\n%s", kUsage);
    return std::nullopt;
  }
  if (args.smooth && args.lag_s) {
    std::fprintf(stderr, "armtrack fuse: --smooth and --lag are two different tracks; give one\n");
    return std::nullopt;
  }
  return args;
}

// The method must match where the IMU is worn (the deterministic method needs the upper arm).
bool check_method(est::Method method, est::ImuSegment segment) {
  const bool upper = segment == est::ImuSegment::kUpperArm;
  if (upper == (method == est::Method::kDeterministic)) return true;
  std::fprintf(stderr,
               "armtrack fuse: --method %s needs an IMU on the %s, but subject.yaml has imu_segment: %s\n",
               method_name(method), upper ? "forearm" : "upper arm", upper ? "upper_arm" : "forearm");
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = parse_args(argc, argv);
  if (!args) return 2;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (!std::filesystem::is_directory(args->session)) {
      std::fprintf(stderr, "armtrack fuse: %s: expected a session folder, no such directory\n",
                   args->session.c_str());
      return 1;
    }
    // The truth is not fused: left unread.
    const io::SessionFolder session = io::read_session_folder(args->session, /*with_truth=*/false);
    const est::Method method = args->method.value_or(session.subject.imu_segment == est::ImuSegment::kUpperArm
                                                         ? est::Method::kDeterministic
                                                         : est::Method::kEkfLm);
    if (!check_method(method, session.subject.imu_segment)) return 2;
    if (args->lag_s && method == est::Method::kDeterministic) {
      std::fprintf(stderr,
                   "armtrack fuse: --lag: the deterministic method has no lagged track (it is per "
                   "frame); use a forearm IMU session or leave --lag out\n");
      return 2;
    }
    if (args->smooth && method == est::Method::kDeterministic)
      std::fprintf(stderr,
                   "armtrack fuse: note: --smooth has no effect on the deterministic method (per frame)\n");
    est::TrackerOptions options;
    options.method = method;
    options.orientation.enabled = args->gyro_aided;
    options.lagged = args->lag_s.has_value();
    options.fixed_lag.lag_s = args->lag_s.value_or(options.fixed_lag.lag_s);
    options.causal = !args->lag_s;  // --lag writes the lagged track only: the causal filter is not run
    const est::BatchResult result = est::fuse_session(session.imu, session.detections, session.camera,
                                                      session.subject, options, args->smooth);
    const auto output = args->output.value_or(args->session / "states.csv");
    const auto& states = args->lag_s ? result.lagged : result.estimates;
    io::write_states_csv(output, states);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& s = result.stats;
    std::fprintf(stderr,
                 "armtrack fuse %s: %s%s, %zu IMU rows, %zu detections -> %zu states in %s (%.3f s)\n",
                 kVersion, method_name(method),
                 args->smooth && method != est::Method::kDeterministic ? " --smooth"
                 : args->lag_s                                         ? " --lag"
                                                                       : "",
                 session.imu.size(), session.detections.size(), states.size(), output.c_str(), seconds);
    if (args->lag_s) {
      const auto& l = result.lagged_stats;
      std::fprintf(stderr,
                   "  lagged track: L %.3f s, %ld solves (%ld iterations), second roots tried %ld, switched "
                   "%ld, restarts %ld, camera stamps late by %.1f ms (estimated)\n",
                   options.fixed_lag.lag_s, l.solves, l.iterations, l.spawned, l.switched, l.restarts,
                   -result.lagged_time_offset_s * 1000.0);
    } else {
      std::fprintf(stderr,
                   "  fused %ld, gated out %ld, synthetic %ld, late %ld, dropped %ld, restarts %ld, "
                   "camera stamps late by %.1f ms (estimated)\n",
                   s.fused, s.rejected, s.synthetic, s.late, s.too_late, s.reinitialisations,
                   -result.time_offset_s * 1000.0);
    }
    if (states.empty()) {
      std::fprintf(stderr, "armtrack fuse: no state: the session has no usable detection\n");
      return 1;
    }
  } catch (const io::FormatError& e) {
    std::fprintf(stderr, "armtrack fuse: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack fuse: %s\n", e.what());
    return 1;
  }
  return 0;
}
