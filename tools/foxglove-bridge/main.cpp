// armtrack foxglove-bridge: the live bus of some patients as a Foxglove WebSocket endpoint
// (foxglove.websocket.v1), for Foxglove / Lichtblick's "Foxglove WebSocket" connection.
//
// Each patient's partition (patient.CODE) gives six channels, PATIENT_PARTITION/TOPIC: armtrack/imu,
// detection, arm_state, arm_state_lagged, node_health, session_info, JSON-encoded with a JSON Schema.
// Samples are taken on a waitset thread, encoded only when a client is subscribed, and handed to
// the server's per-client queues (bounded, drop-oldest): a slow client never blocks DDS.
#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/topics.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

#include "messages.hpp"
#include "ws_server.hpp"

using namespace armtrack;
using namespace std::chrono_literals;

namespace {

struct BridgeOptions {
  std::string patients;               // comma-separated patient codes
  std::string address = "127.0.0.1";  // listen address: loopback, the protocol has no authentication
  int64_t port = 8765;                // TCP port; 0 = any free port (printed)
  int64_t queue = 256;                // messages waiting per client before the oldest is dropped
  int64_t max_clients = 64;           // more connections are refused
  double duration = 0.0;              // s; 0 = until Ctrl-C
};

/// One DDS reader feeding one bridge channel.
struct Feed {
  virtual ~Feed() = default;
  virtual void drain(bridge::Server& server) = 0;
  virtual dds::ReadCondition& condition() = 0;
};

template <class T>
struct TypedFeed : Feed {
  dds::Topic<T> topic;
  dds::Reader<T> reader;
  dds::ReadCondition cond;
  std::uint32_t channel;
  std::vector<dds::Sample<T>> buf;
  /// stream: T's own, or another stream of the same type (kArmStateLagged), with its profile.
  TypedFeed(const dds::Participant& p, const dds::Subscriber& s, std::uint32_t ch,
            qos::Stream stream = qos::stream_of<T>())
      : topic(qos::make_topic<T>(p, stream)),
        reader(qos::make_reader(s, topic, stream)),
        cond(reader),
        channel(ch) {}
  void drain(bridge::Server& server) override {
    buf.clear();
    while (reader.take(buf) > 0) {
    }
    const auto received = static_cast<std::uint64_t>(dds::now_ns());
    if (!server.wanted(channel)) return;  // nobody listens: no encoding
    for (const auto& s : buf)
      if (s.info.valid_data)
        server.publish(channel, received,
                       std::make_shared<const std::string>(bridge::encode(bridge::to_json(s.data))));
  }
  dds::ReadCondition& condition() override { return cond; }
};

template <class T>
bridge::ChannelInfo channel_info(std::uint32_t id, const std::string& patient, const char* topic,
                                 const char* type) {
  T example{};
  return {id,
          qos::patient_partition(patient) + "/" + topic,
          "json",
          std::string("armtrack::msg::") + type,
          bridge::json_schema(bridge::to_json(example), type),
          "jsonschema"};
}

}  // namespace

int main(int argc, char** argv) {
  BridgeOptions o;
  live::Options opts(
      "armtrack foxglove-bridge",
      "The live bus of the given patients as a Foxglove WebSocket (foxglove.websocket.v1) endpoint.");
  opts.add("patients", o.patients, "patient codes to bridge, comma-separated (e.g. A,B)");
  opts.add("address", o.address, "listen address; the protocol has no authentication: keep loopback");
  opts.add("port", o.port, "TCP port; 0 = any free port");
  opts.add("queue", o.queue, "messages waiting per client; when full the oldest is dropped");
  opts.add("max-clients", o.max_clients, "connections served at once");
  opts.add("duration", o.duration, "seconds to run; 0 = until Ctrl-C");
  if (auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  const auto patients = live::split_list(o.patients);
  if (patients.empty()) {
    std::fprintf(stderr,
                 "armtrack foxglove-bridge: --patients expected one or more patient codes (A,B), got '%s'\n",
                 o.patients.c_str());
    return 2;
  }
  for (const auto& p : patients)
    if (!qos::valid_patient_code(p)) {
      std::fprintf(stderr,
                   "armtrack foxglove-bridge: --patients: '%s' is not a patient code ([A-Za-z0-9_-]{1,64})\n",
                   p.c_str());
      return 2;
    }
  if (o.port < 0 || o.port > 65535 || o.queue < 1 || o.max_clients < 1) {
    std::fprintf(stderr,
                 "armtrack foxglove-bridge: expected --port 0..65535, --queue >= 1, --max-clients >= 1\n");
    return 2;
  }
  opts.print_effective();
  live::install_stop_handler();

  dds::Participant p;
  std::vector<std::unique_ptr<dds::Subscriber>> subscribers;
  std::vector<std::unique_ptr<Feed>> feeds;
  std::vector<bridge::ChannelInfo> channels;
  std::uint32_t next = 1;
  for (const auto& code : patients) {
    subscribers.push_back(
        std::make_unique<dds::Subscriber>(p, qos::partition_qos(qos::patient_partition(code))));
    const auto& s = *subscribers.back();
    auto add = [&](auto feed, bridge::ChannelInfo info) {
      feeds.push_back(std::move(feed));
      channels.push_back(std::move(info));
      ++next;
    };
    add(std::make_unique<TypedFeed<armtrack_msg_ImuSample>>(p, s, next),
        channel_info<armtrack_msg_ImuSample>(next, code, "armtrack/imu", "ImuSample"));
    add(std::make_unique<TypedFeed<armtrack_msg_Detection>>(p, s, next),
        channel_info<armtrack_msg_Detection>(next, code, "armtrack/detection", "Detection"));
    add(std::make_unique<TypedFeed<armtrack_msg_ArmState>>(p, s, next),
        channel_info<armtrack_msg_ArmState>(next, code, "armtrack/arm_state", "ArmState"));
    add(std::make_unique<TypedFeed<armtrack_msg_ArmState>>(p, s, next, qos::Stream::kArmStateLagged),
        channel_info<armtrack_msg_ArmState>(next, code, qos::profile(qos::Stream::kArmStateLagged).topic,
                                            "ArmState"));
    add(std::make_unique<TypedFeed<armtrack_msg_NodeHealth>>(p, s, next),
        channel_info<armtrack_msg_NodeHealth>(next, code, "armtrack/node_health", "NodeHealth"));
    add(std::make_unique<TypedFeed<armtrack_msg_SessionInfo>>(p, s, next),
        channel_info<armtrack_msg_SessionInfo>(next, code, "armtrack/session_info", "SessionInfo"));
  }
  bridge::ServerOptions so;
  so.address = o.address;
  so.port = static_cast<std::uint16_t>(o.port);
  so.queue_per_client = static_cast<std::size_t>(o.queue);
  so.max_clients = static_cast<std::size_t>(o.max_clients);
  std::unique_ptr<bridge::Server> server;
  try {
    server = std::make_unique<bridge::Server>(so, channels);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack foxglove-bridge: %s\n", e.what());
    return 1;
  }
  std::printf(
      "foxglove-bridge: listening on ws://%s:%u (foxglove.websocket.v1, %zu channels of %zu patient(s)); "
      "no authentication%s\n",
      o.address.c_str(), server->port(), channels.size(), patients.size(),
      o.address.rfind("127.", 0) == 0 || o.address == "::1" ? ": loopback only"
                                                            : ": REACHABLE FROM THE NETWORK");
  std::fflush(stdout);

  dds::WaitSet ws(p);
  for (std::size_t i = 0; i < feeds.size(); ++i)
    ws.attach(feeds[i]->condition(), static_cast<dds_attach_t>(i));
  const auto start = std::chrono::steady_clock::now();
  while (!live::stop_requested()) {
    ws.wait(100ms);
    for (auto& f : feeds) f->drain(*server);
    if (o.duration > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(o.duration))
      break;
  }
  std::uint64_t sent = 0, dropped = 0;
  const auto clients = server->clients();
  for (const auto& c : clients) sent += c.sent, dropped += c.dropped;
  server->stop();
  std::fprintf(
      stderr,
      "foxglove-bridge: stopped; %zu client(s) connected, %llu messages sent, %llu dropped (slow clients)\n",
      clients.size(), static_cast<unsigned long long>(sent), static_cast<unsigned long long>(dropped));
  return 0;
}
