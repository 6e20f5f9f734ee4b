// armtrack: the one command. Like git, `armtrack NAME ARGS...` runs the executable `armtrack-NAME`
// that sits beside it (build/bin/), so each area builds its own tool without touching the others.
#include <armtrack/version.hpp>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace {

struct Command {
  std::string_view name;
  std::string_view summary;
};

// Every command, in the order `armtrack help` lists them.
constexpr Command kCommands[] = {
    {"demo", "run a whole simulated (or real) session live on DDS and show its accuracy"},
    {"fuse", "fuse a session folder offline into states.csv (paper methods and beyond)"},
    {"sim", "simulate a session folder (IMU, detections, truth; --video renders the webcam)"},
    {"eval", "compare states.csv with truth.csv: per-axis errors as in the paper's tables"},
    {"track", "track the wrist band in a video: detections.csv"},
    {"render", "render the webcam video of a simulated session folder"},
    {"calibrate", "camera intrinsics from chessboard images; extrinsics from the IMU patch"},
    {"can", "decode candump logs into imu.csv, encode imu.csv as Xsens MTi CAN frames"},
    {"orient", "orientation filter for raw IMU recordings (gyro + accelerometer [+ magnetometer])"},
    {"session", "open and close a tracking session on the bus (publishes SessionInfo)"},
    {"monitor", "live view of the bus: rates, deadlines, liveliness, latency"},
    {"sessions", "list, inspect, export, report and delete recorded sessions"},
    {"playback", "replay a recorded session onto the bus"},
    {"portal",
     "the clinician portal: HTTPS pages of the sessions, live and recorded; its accounts and audit log"},
    {"foxglove-bridge", "the live bus of some patients as a Foxglove WebSocket endpoint (loopback)"},
    {"imu-node", "node: IMU source (CAN, candump log, CSV, simulator) -> ImuSample"},
    {"vision-node", "node: camera or video -> wrist-band tracker -> Detection"},
    {"fusion-node", "node: ImuSample + Detection + SessionInfo -> ArmState"},
    {"recorder", "node: records every armtrack topic of a partition into the session store"},
    {"home", "a patient's home: its nodes, recorder and the link sending every session to the hospital"},
    {"hospital", "the hospital's end of the link: every enrolled home's sessions, live streams, link state"},
    {"pki", "the hospital's PKI for the link: init, enroll a home, revoke, list"},
    {"home-link", "node: the home's end of the link (started by armtrack home)"},
};

std::filesystem::path self_dir() {
  std::error_code ec;
  auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : exe.parent_path();
}

void print_help(const std::filesystem::path& dir) {
  std::printf("armtrack %s - vision + inertial arm tracking for home-based rehabilitation\n\n",
              armtrack::kVersion);
  std::printf("usage: armtrack COMMAND [ARGS...]   (armtrack COMMAND --help for its options)\n\n");
  for (const auto& c : kCommands) {
    const bool built = std::filesystem::exists(dir / ("armtrack-" + std::string(c.name)));
    std::printf("  %-12s %.*s%s\n", std::string(c.name).c_str(), static_cast<int>(c.summary.size()),
                c.summary.data(), built ? "" : " (not built)");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const auto dir = self_dir();
  if (argc < 2 || std::string_view(argv[1]) == "help" || std::string_view(argv[1]) == "--help" ||
      std::string_view(argv[1]) == "-h") {
    print_help(dir);
    return argc < 2 ? 2 : 0;
  }
  if (std::string_view(argv[1]) == "--version") {
    std::printf("armtrack %s\n", armtrack::kVersion);
    return 0;
  }
  const std::string name = argv[1];
  bool known = false;
  for (const auto& c : kCommands) known = known || c.name == name;
  const auto exe = dir / ("armtrack-" + name);
  if (!known || !std::filesystem::exists(exe)) {
    std::fprintf(stderr, "armtrack: '%s' is not a command%s. Run 'armtrack help' for the list.\n",
                 name.c_str(), known ? " that was built" : "");
    return 2;
  }
  std::vector<char*> args;
  std::string arg0 = exe.string();
  args.push_back(arg0.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(arg0.c_str(), args.data());
  std::fprintf(stderr, "armtrack: could not start %s: %s\n", arg0.c_str(), std::strerror(errno));
  return 127;
}
