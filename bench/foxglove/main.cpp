// armtrack-bench-foxglove [--seconds S] [--clients N]
// armtrack-foxglove-bridge against its targets. This benchmark publishes ArmState and ImuSample at
// 100 Hz on a patient partition, starts the bridge (build/bin, port 0) and connects WebSocket
// clients (Boost.Beast) subscribed to both:
//  (1) one client: the time added between the bridge's DDS receipt (the messageData timestamp) and
//      the client's receipt, p50/p99 (target p99 <= 2 ms), and DDS write -> client for reference;
//  (2) N clients (20): the bridge's CPU (utime + stime from /proc over the run; target <= 10 % of
//      a core), and the same latency (for reference: it includes N client threads on the same cores).
// Exits 1 when a target is missed. Both ends read CLOCK_REALTIME on the same host.
#include <armtrack/dds/clock.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/qos/topics.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

extern char** environ;

namespace {
using namespace armtrack;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr double kTargetP99Ms = 2.0;
constexpr double kTargetCpu = 0.10;

struct Bridge {
  pid_t pid = -1;
  int port = 0;
};

Bridge start_bridge(const std::filesystem::path& exe, const std::string& patient) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  const std::string path = exe.string();
  std::vector<std::string> args = {path, "--patients", patient, "--port", "0", "--queue", "1024"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Bridge b;
  if (posix_spawn(&b.pid, path.c_str(), &fa, nullptr, argv.data(), environ) != 0)
    throw std::runtime_error("cannot start " + path +
                             " (build it: cmake --build build --target armtrack-foxglove-bridge)");
  close(fds[1]);
  std::string line;
  char c;
  while (read(fds[0], &c, 1) == 1 && c != '\n') line += c;
  close(fds[0]);
  const auto at = line.find("127.0.0.1:");
  if (at == std::string::npos) throw std::runtime_error("the bridge did not say where it listens: " + line);
  b.port = std::stoi(line.substr(at + 10));
  return b;
}

double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  std::istringstream f(s.substr(s.rfind(')') + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && f >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

/// One WebSocket client: subscribes to the patient's arm_state and imu; records latencies.
struct Client {
  std::mutex mutex;
  live::LatencyStats added_us{1 << 16}, end_to_end_us{1 << 16};
  std::atomic<std::uint64_t> received{0};
  std::thread thread;
  std::atomic<bool> ready{false};
};

void run_client(Client& c, int port, const std::string& patient, const std::atomic<bool>& stop) {
  boost::asio::io_context io;
  websocket::stream<tcp::socket> ws(io);
  boost::asio::connect(ws.next_layer(), tcp::resolver(io).resolve("127.0.0.1", std::to_string(port)));
  ws.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
    r.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
  }));
  ws.handshake("127.0.0.1", "/");
  beast::flat_buffer buf;
  nlohmann::json subs = nlohmann::json::array();
  while (subs.empty()) {
    ws.read(buf);
    const auto j = nlohmann::json::parse(beast::buffers_to_string(buf.data()));
    buf.consume(buf.size());
    if (j["op"] != "advertise") continue;
    for (const auto& ch : j["channels"]) {
      const std::string t = ch["topic"];
      if (t == "patient." + patient + "/armtrack/arm_state" || t == "patient." + patient + "/armtrack/imu")
        subs.push_back({{"id", subs.size()}, {"channelId", ch["id"]}});
    }
  }
  ws.write(boost::asio::buffer(nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
  c.ready = true;
  ws.next_layer().non_blocking(false);
  while (!stop) {
    beast::error_code ec;
    ws.read(buf, ec);
    if (ec) break;
    const auto now = dds::now_ns();
    if (!ws.got_binary() || buf.size() < 13) {
      buf.consume(buf.size());
      continue;
    }
    std::uint64_t receive_ns = 0;
    std::memcpy(&receive_ns, static_cast<const char*>(buf.data().data()) + 5, 8);
    const std::string payload(static_cast<const char*>(buf.data().data()) + 13, buf.size() - 13);
    buf.consume(buf.size());
    const auto at = payload.find("\"t_meas_ns\":");
    const long long t_meas = at == std::string::npos ? 0 : std::stoll(payload.substr(at + 12));
    std::lock_guard lk(c.mutex);
    c.added_us.add(static_cast<double>(now - static_cast<std::int64_t>(receive_ns)) * 1e-3);
    if (t_meas > 0) c.end_to_end_us.add(static_cast<double>(now - t_meas) * 1e-3);
    ++c.received;
  }
  beast::error_code ec;
  ws.next_layer().close(ec);
}

struct Phase {
  double added_p50_ms, added_p99_ms, e2e_p99_ms, cpu;
  std::uint64_t received, published;
};

Phase run_phase(const std::filesystem::path& bridge_exe, int clients, double seconds) {
  const std::string patient = "BENCH" + std::to_string(getpid());
  dds::Participant p;
  dds::Publisher pub(p, qos::partition_qos(qos::patient_partition(patient)));
  auto arm_t = qos::make_topic<armtrack_msg_ArmState>(p);
  auto imu_t = qos::make_topic<armtrack_msg_ImuSample>(p);
  auto arm_w = qos::make_writer(pub, arm_t);
  auto imu_w = qos::make_writer(pub, imu_t);
  const Bridge b = start_bridge(bridge_exe, patient);
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<Client>> cs;
  for (int i = 0; i < clients; ++i) {
    cs.push_back(std::make_unique<Client>());
    auto* c = cs.back().get();
    c->thread = std::thread([c, &b, &patient, &stop] {
      try {
        run_client(*c, b.port, patient, stop);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "client: %s\n", e.what());
      }
    });
  }
  for (auto& c : cs)
    while (!c->ready) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  arm_w.wait_for_readers(1, DDS_SECS(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double cpu0 = cpu_seconds(b.pid);
  const auto t0 = Clock::now();
  std::uint64_t n = 0;
  armtrack_msg_ArmState a{};
  armtrack_msg_ImuSample s{};
  std::strcpy(a.patient_id, patient.c_str());
  std::strcpy(s.patient_id, patient.c_str());
  for (auto next = t0; Clock::now() - t0 < std::chrono::duration<double>(seconds); ++n) {
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
    s.sequence_number = a.sequence_number = n;
    s.t_meas_ns = a.t_meas_ns = dds::now_ns();
    a.p_wrist_W = {0.3 + 1e-3 * static_cast<double>(n % 100), 0.2, 0.9};
    imu_w.write(s);
    arm_w.write(a);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = (cpu_seconds(b.pid) - cpu0) / wall;
  stop = true;
  kill(b.pid, SIGINT);
  int st = 0;
  waitpid(b.pid, &st, 0);
  for (auto& c : cs) c->thread.join();
  live::LatencyStats added(1 << 20), e2e(1 << 20);
  std::uint64_t received = 0;
  for (auto& c : cs) {
    received += c->received;
    // Percentiles over every client's samples (each client keeps its most recent 65536).
    for (double q = 0.0005; q < 1.0; q += 0.001) {
      added.add(c->added_us.percentile(q));
      e2e.add(c->end_to_end_us.percentile(q));
    }
  }
  return {added.percentile(0.5) * 1e-3,
          added.percentile(0.99) * 1e-3,
          e2e.percentile(0.99) * 1e-3,
          cpu,
          received,
          2 * n * static_cast<std::uint64_t>(clients)};
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10.0;
  int clients = 20;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--clients")) clients = std::stoi(argv[i + 1]);
  }
  const auto exe = std::filesystem::read_symlink("/proc/self/exe").parent_path() / "armtrack-foxglove-bridge";
  bool ok = true;
  for (int n : {1, clients}) {
    const auto r = run_phase(exe, n, seconds);
    // The latency target is the single client's; with N clients it is shown beside it.
    const bool lat_ok = n != 1 || r.added_p99_ms <= kTargetP99Ms, cpu_ok = n == 1 || r.cpu <= kTargetCpu;
    ok = ok && lat_ok && cpu_ok;
    std::printf("%2d client(s), ArmState + ImuSample at 100 Hz, %.0f s: received %llu of %llu\n", n, seconds,
                static_cast<unsigned long long>(r.received), static_cast<unsigned long long>(r.published));
    std::printf("  DDS receipt -> client receipt p50 %.3f ms p99 %.3f ms%s\n", r.added_p50_ms, r.added_p99_ms,
                n != 1 ? ""
                       : (std::string("   target p99 <= ") + std::to_string(kTargetP99Ms).substr(0, 3) +
                          " ms   " + (lat_ok ? "met" : "MISSED"))
                             .c_str());
    std::printf("  DDS write -> client receipt p99 %.3f ms (reference)\n", r.e2e_p99_ms);
    std::printf("  bridge CPU %.1f %% of a core%s\n", 100 * r.cpu,
                n == 1 ? "" : (std::string("   target <= 10 %   ") + (cpu_ok ? "met" : "MISSED")).c_str());
  }
  return ok ? 0 : 1;
}
