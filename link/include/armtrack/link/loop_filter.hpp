#pragma once
#include <armtrack/dds/types.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace armtrack::link {

/// Live samples that are not news: one the relay has passed on before, or the hospital's own link
/// state. A home and a hospital on one bus (a test on one machine) would otherwise pass each other's
/// relayed samples back and forth for ever; on their own buses it drops nothing.
class LoopFilter {
 public:
  bool fresh(const armtrack_msg_ArmState& s);     ///< newer than the last ArmState
  bool fresh(const armtrack_msg_NodeHealth& h);   ///< newer for its node and topic, and not the link's
  bool fresh(const armtrack_msg_SessionInfo& s);  ///< differs from the last one of its session

 private:
  std::int64_t last_arm_ = 0;
  std::map<std::string, std::int64_t> health_;
  std::map<std::string, std::vector<unsigned char>> sessions_;
};

}  // namespace armtrack::link
