#pragma once
// Every QoS decision of armtrack, one named profile per kind of stream. Nodes take their QoS from
// here and never call dds_qset_* themselves. Each profile documents why (see profiles.cpp and
// `armtrack monitor --qos`).
#include <armtrack/dds/entity.hpp>

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace armtrack::qos {

/// The kinds of stream on the armtrack bus.
/// kArmStateLagged: the fixed-lag smoother's track (issue #16), ArmState on a topic of its own.
enum class Stream { kImu, kDetection, kArmState, kSessionInfo, kNodeHealth, kArmStateLagged };

inline constexpr Stream kAllStreams[] = {Stream::kImu,         Stream::kDetection,  Stream::kArmState,
                                         Stream::kSessionInfo, Stream::kNodeHealth, Stream::kArmStateLagged};

/// A profile in plain numbers: what profiles.cpp turns into dds_qos_t, and what the monitor shows.
struct Profile {
  const char* name;                           ///< profile name, e.g. "imu"
  const char* topic;                          ///< DDS topic name, e.g. "armtrack/imu"
  const char* why;                            ///< one line: why these choices
  double nominal_rate_hz;                     ///< expected publication rate per instance; 0 = event-driven
  bool reliable;                              ///< RELIABLE (true) or BEST_EFFORT
  int history_depth;                          ///< KEEP_LAST depth per instance (readers and writers)
  std::chrono::nanoseconds deadline;          ///< max time between samples of an instance; 0 = none
  std::chrono::nanoseconds liveliness_lease;  ///< AUTOMATIC liveliness lease; 0 = infinite
  bool transient_local;                   ///< TRANSIENT_LOCAL durability (late joiners get the last sample)
  int max_instances;                      ///< resource limit: instances per reader/writer
  std::chrono::nanoseconds max_blocking;  ///< reliable writer's max blocking time when history is full
  bool keep_all = false;                  ///< KEEP_ALL history (history_depth then bounds each instance)
};

/// The profile of a stream.
const Profile& profile(Stream stream);

/// Topic QoS (reliability, durability, history): what every participant agrees on for the topic.
dds::Qos topic_qos(Stream stream);
/// Writer QoS: the profile plus latency budget 0 (a non-zero budget stalls the last sample, FACTS.md).
dds::Qos writer_qos(Stream stream);
/// Reader QoS: the profile (deadline, liveliness, history, resource limits).
dds::Qos reader_qos(Stream stream);

/// Publisher/subscriber QoS carrying one partition (or a wildcard pattern for readers: "patient.*").
dds::Qos partition_qos(std::string_view partition);

/// True for a valid pseudonymous patient code: [A-Za-z0-9_-]{1,64}.
bool valid_patient_code(std::string_view code);
/// The live partition of a patient: "patient.CODE". Throws std::invalid_argument for a bad code.
std::string patient_partition(std::string_view code);
/// The playback partition of a patient: "playback.CODE" (never mixes with the live one).
std::string playback_partition(std::string_view code);
/// Every patient's live partition, for readers (the recorder with --all).
inline constexpr const char* kAllPatientsPartition = "patient.*";

}  // namespace armtrack::qos
