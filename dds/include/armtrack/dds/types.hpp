#pragma once
// Binds each generated C type to its topic descriptor.
#include <dds/dds.h>

#include "armtrack.h"

namespace armtrack::dds {

template <class T>
struct TypeTraits;

#define ARMTRACK_DDS_TYPE(T)                                                               \
  template <>                                                                              \
  struct TypeTraits<armtrack_msg_##T> {                                                    \
    static const dds_topic_descriptor_t* descriptor() { return &armtrack_msg_##T##_desc; } \
    static constexpr const char* kTypeName = "armtrack::msg::" #T;                         \
  };
ARMTRACK_DDS_TYPE(ImuSample)
ARMTRACK_DDS_TYPE(Detection)
ARMTRACK_DDS_TYPE(ArmState)
ARMTRACK_DDS_TYPE(SessionInfo)
ARMTRACK_DDS_TYPE(NodeHealth)
ARMTRACK_DDS_TYPE(LinkBatch)
ARMTRACK_DDS_TYPE(LinkAck)
#undef ARMTRACK_DDS_TYPE

}  // namespace armtrack::dds
