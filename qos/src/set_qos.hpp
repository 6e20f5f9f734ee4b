#pragma once
// Internal: a Profile's numbers into a dds_qos_t (shared by the bus's and the link's profiles).
#include <armtrack/qos/profiles.hpp>

namespace armtrack::qos::detail {

/// Reliability, durability, history and resource limits (topic, reader and writer QoS).
void set_common(dds_qos_t* q, const Profile& p);
/// set_common plus deadline and liveliness (reader and writer QoS).
void set_endpoint(dds_qos_t* q, const Profile& p);

}  // namespace armtrack::qos::detail
