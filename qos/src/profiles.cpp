#include <armtrack/qos/profiles.hpp>

#include "set_qos.hpp"

#include <stdexcept>

namespace armtrack::qos {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

namespace {

// Deadlines are a few nominal periods: one late sample on a loaded machine is jitter, several in a
// row mean the stream has stopped. Liveliness leases are longer than deadlines so that a pause reads
// as "deadline missed" and a dead process as "liveliness lost".
const Profile kProfiles[] = {
    {"imu", "armtrack/imu",
     "100 Hz sensor stream: reliable so the recorder and fusion see every sample; 2 s of history "
     "bounds memory and covers a detection's camera latency; deadline 5 periods",
     100.0, true, 200, milliseconds(50), seconds(1), false, 16, milliseconds(10)},
    {"detection", "armtrack/detection",
     "25 Hz camera stream: reliable (a dropped detection is lost accuracy); 2 s of history; "
     "deadline 5 frame periods",
     25.0, true, 50, milliseconds(200), seconds(1), false, 16, milliseconds(10)},
    {"arm_state", "armtrack/arm_state",
     "100 Hz fusion output: reliable for the recorder and clinician views; 2 s of history; deadline "
     "5 periods",
     100.0, true, 200, milliseconds(50), seconds(1), false, 64, milliseconds(10)},
    {"session_info", "armtrack/session_info",
     "one sample per session: transient-local so a late or restarted node gets the open session; "
     "depth 1 per session; no deadline; its writer leaving ends the session",
     0.0, true, 1, nanoseconds(0), seconds(2), true, 256, milliseconds(100)},
    {"node_health", "armtrack/node_health",
     "1 Hz status: best effort (the next report supersedes a lost one), depth 1 per node and topic, "
     "deadline 3 report periods",
     1.0, false, 1, seconds(3), seconds(5), false, 1024, milliseconds(0)},
    {"arm_state_lagged", "armtrack/arm_state_lagged",
     "100 Hz fixed-lag track (each state L behind the data, lag_s): arm_state's choices; it starts L "
     "after the causal track and in bursts of one camera frame (4 states every 40 ms), hence "
     "deadline 10 periods",
     100.0, true, 200, milliseconds(100), seconds(1), false, 64, milliseconds(10)},
};

}  // namespace

namespace detail {

void set_common(dds_qos_t* q, const Profile& p) {
  if (p.reliable)
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, p.max_blocking.count());
  else
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q, p.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (p.keep_all)
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  else
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, p.history_depth);
  // Bounded resources: every stream has a fixed worst case, whatever the load.
  dds_qset_resource_limits(q, p.max_instances * p.history_depth, p.max_instances, p.history_depth);
  // Destination order stays BY_RECEPTION (the default): a reader requesting BY_SOURCE_TIMESTAMP
  // would not match writers of vendors that do not offer it. Measurement times are in the samples.
}

void set_endpoint(dds_qos_t* q, const Profile& p) {
  set_common(q, p);
  dds_qset_deadline(q, p.deadline.count() > 0 ? p.deadline.count() : DDS_INFINITY);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC,
                      p.liveliness_lease.count() > 0 ? p.liveliness_lease.count() : DDS_INFINITY);
}

}  // namespace detail

using detail::set_common;
using detail::set_endpoint;

const Profile& profile(Stream stream) { return kProfiles[static_cast<int>(stream)]; }

dds::Qos topic_qos(Stream stream) {
  dds::Qos q;
  set_common(q.get(), profile(stream));
  return q;
}

dds::Qos writer_qos(Stream stream) {
  dds::Qos q;
  set_endpoint(q.get(), profile(stream));
  dds_qset_latency_budget(q.get(), 0);
  // Keep the data of a writer that goes away from being disposed: the recorder still has it, and a
  // restarted node publishes the same instance again.
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

dds::Qos reader_qos(Stream stream) {
  dds::Qos q;
  set_endpoint(q.get(), profile(stream));
  return q;
}

dds::Qos partition_qos(std::string_view partition) {
  dds::Qos q;
  const std::string name(partition);
  dds_qset_partition1(q.get(), name.c_str());
  return q;
}

bool valid_patient_code(std::string_view code) {
  if (code.empty() || code.size() > 64) return false;
  for (char c : code) {
    const bool ok =
        (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

namespace {
std::string checked_partition(std::string_view prefix, std::string_view code) {
  if (!valid_patient_code(code))
    throw std::invalid_argument("patient code '" + std::string(code) +
                                "' is not valid: expected 1 to 64 characters from A-Z a-z 0-9 _ - "
                                "(a pseudonymous code, never a name)");
  return std::string(prefix) + std::string(code);
}
}  // namespace

std::string patient_partition(std::string_view code) { return checked_partition("patient.", code); }
std::string playback_partition(std::string_view code) { return checked_partition("playback.", code); }

}  // namespace armtrack::qos
