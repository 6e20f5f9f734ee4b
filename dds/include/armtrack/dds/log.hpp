#pragma once
// Cyclone's own log lines, routed to a function of ours: what a program needs to translate Cyclone's
// messages (e.g. a DDS Security refusal) into plain words for people.
#include <dds/dds.h>

#include <cstdint>
#include <functional>
#include <string_view>

namespace armtrack::dds {

/// One line Cyclone logged: its category (DDS_LC_ERROR, DDS_LC_WARNING, DDS_LC_INFO, or a trace
/// category such as DDS_LC_DISCOVERY), the domain id (UINT32_MAX when global) and the text without its
/// header (time, thread), without the trailing newline.
struct LogLine {
  uint32_t category = 0;
  uint32_t domain = 0;
  std::string_view text;
};

/// While alive, every line Cyclone logs goes to `fn` instead of stderr: errors, warnings and info
/// always; trace categories too when `trace_mask` is not 0 (dds_set_log_mask: e.g. DDS_LC_DISCOVERY;
/// the domains' <Tracing> configuration also selects categories). Cyclone has one sink per process:
/// keep one LogSink alive at a time. `fn` runs on Cyclone's threads, possibly several at once: keep it
/// short and thread-safe. The destructor restores Cyclone's default sink.
class LogSink {
 public:
  explicit LogSink(std::function<void(const LogLine&)> fn, uint32_t trace_mask = 0);
  ~LogSink();
  LogSink(const LogSink&) = delete;
  LogSink& operator=(const LogSink&) = delete;

 private:
  static void deliver(void* self, const dds_log_data_t* data);
  std::function<void(const LogLine&)> fn_;
  bool trace_ = false;
};

}  // namespace armtrack::dds
