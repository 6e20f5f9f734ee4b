#include <armtrack/qos/link_profiles.hpp>

#include "set_qos.hpp"

namespace armtrack::qos {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

namespace {

// Over the WAN a sample can be late by a TCP retransmission (an RTO of 200 ms or more on a lossy
// uplink): deadlines are a second, several round trips, so that loss alone never reads as a missed
// deadline (FACTS.md: a 100 ms deadline fired on packet loss alone). Leases outlast a TCP
// reconnection; the link's own watchdog (link/) notices a dead connection in seconds anyway.
const Profile kLinkProfiles[] = {
    {"link_batch", "armtrack/link/batch",
     "stored rows, home -> hospital: reliable keep-all; the home's own window (link/flow.hpp) keeps "
     "far fewer than the 256 batches the writer may hold in flight, so a write never waits; no deadline "
     "(batches come when there is something to send)",
     0.0, true, 256, nanoseconds(0), seconds(10), false, 4, milliseconds(100), true},
    {"link_ack", "armtrack/link/ack",
     "hospital -> home: heartbeat once a second, a receipt per batch, commits: reliable keep-all, "
     "small samples; the home's watchdog reads a silence of a few seconds as a dead link",
     1.0, true, 1024, nanoseconds(0), seconds(10), false, 4, milliseconds(100), true},
    {"link_arm_state", "armtrack/arm_state",
     "live ArmState over the WAN, decimated to 25 Hz (a clinician's view): best effort (TCP already "
     "retransmits; the store-and-forward copy is complete), depth 1; deadline 1 s (WAN jitter and "
     "retransmissions)",
     kLiveArmRateHz, false, 1, seconds(1), seconds(10), false, 4, milliseconds(0)},
    {"link_node_health", "armtrack/node_health",
     "the home's NodeHealth over the WAN, once a second per node and topic: best effort, depth 1, "
     "deadline 3 report periods",
     1.0, false, 1, seconds(3), seconds(10), false, 256, milliseconds(0)},
    {"link_session_info", "armtrack/session_info",
     "the home's SessionInfo over the WAN: reliable transient-local, so that a hospital that joins "
     "late (or restarted) sees the open session",
     0.0, true, 1, nanoseconds(0), seconds(10), true, 256, milliseconds(100)},
};

// The hospital's local bus: ArmState as it arrives from the WAN.
const Profile kRelayedArmState = {
    "relayed_arm_state",
    "armtrack/arm_state",
    "ArmState relayed from a home at the hospital: 25 Hz with the WAN's jitter, reliable on the "
    "hospital's bus, 2 s of history, deadline 1 s",
    kLiveArmRateHz,
    true,
    50,
    seconds(1),
    seconds(10),
    false,
    256,
    milliseconds(10)};

}  // namespace

const Profile& link_profile(LinkStream stream) { return kLinkProfiles[static_cast<int>(stream)]; }

dds::Qos link_topic_qos(LinkStream stream) {
  dds::Qos q;
  detail::set_common(q.get(), link_profile(stream));
  return q;
}

dds::Qos link_writer_qos(LinkStream stream) {
  dds::Qos q;
  detail::set_endpoint(q.get(), link_profile(stream));
  dds_qset_latency_budget(q.get(), 0);
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

dds::Qos link_reader_qos(LinkStream stream) {
  dds::Qos q;
  detail::set_endpoint(q.get(), link_profile(stream));
  return q;
}

const Profile& relayed_profile(Stream stream) {
  return stream == Stream::kArmState ? kRelayedArmState : profile(stream);
}

dds::Qos relayed_writer_qos(Stream stream) {
  if (stream != Stream::kArmState) return writer_qos(stream);
  dds::Qos q;
  detail::set_endpoint(q.get(), kRelayedArmState);
  dds_qset_latency_budget(q.get(), 0);
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

dds::Qos relayed_reader_qos(Stream stream) {
  if (stream != Stream::kArmState) return reader_qos(stream);
  dds::Qos q;
  detail::set_endpoint(q.get(), kRelayedArmState);
  return q;
}

}  // namespace armtrack::qos
