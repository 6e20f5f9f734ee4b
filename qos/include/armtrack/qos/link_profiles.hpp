#pragma once
// The QoS of the home-to-hospital link (issue #14): the streams on the link's own WAN domain, and the
// streams the hospital relays onto its local bus. Like profiles.hpp, one documented profile per kind
// of stream; `armtrack monitor --qos` prints them too.
#include <armtrack/qos/profiles.hpp>

namespace armtrack::qos {

/// Streams on the WAN domain between a home and the hospital.
enum class LinkStream {
  kBatch,     ///< LinkBatch, home -> hospital: stored rows and manifests (store-and-forward)
  kAck,       ///< LinkAck, hospital -> home: heartbeats, receipts, commits
  kArmState,  ///< ArmState, home -> hospital, live, decimated
  kHealth,    ///< NodeHealth, home -> hospital, live
  kSession    ///< SessionInfo, home -> hospital, live
};

inline constexpr LinkStream kAllLinkStreams[] = {LinkStream::kBatch, LinkStream::kAck, LinkStream::kArmState,
                                                 LinkStream::kHealth, LinkStream::kSession};

/// The live ArmState rate on the WAN (Hz): what a clinician's view needs, a quarter of the fusion's.
inline constexpr double kLiveArmRateHz = 25.0;

const Profile& link_profile(LinkStream stream);
dds::Qos link_topic_qos(LinkStream stream);
dds::Qos link_writer_qos(LinkStream stream);
dds::Qos link_reader_qos(LinkStream stream);

/// At the hospital, on its local bus: the profile of a stream the link relays there. ArmState arrives
/// at kLiveArmRateHz with the WAN's jitter, so its deadline is that of the WAN (a reader asking for the
/// home's 50 ms would not match); SessionInfo and NodeHealth keep the home's profiles.
const Profile& relayed_profile(Stream stream);
dds::Qos relayed_writer_qos(Stream stream);
dds::Qos relayed_reader_qos(Stream stream);

}  // namespace armtrack::qos
