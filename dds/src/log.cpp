#include <armtrack/dds/log.hpp>

#include <utility>

namespace armtrack::dds {

LogSink::LogSink(std::function<void(const LogLine&)> fn, uint32_t trace_mask)
    : fn_(std::move(fn)), trace_(trace_mask != 0) {
  // With tracing on, the trace sink gets every line (log lines too): the log sink then only keeps
  // them off stderr.
  if (trace_)
    dds_set_log_sink([](void*, const dds_log_data_t*) {}, nullptr);
  else
    dds_set_log_sink(&LogSink::deliver, this);
  if (trace_) {
    dds_set_log_mask(DDS_LOG_MASK | trace_mask);
    dds_set_trace_sink(&LogSink::deliver, this);
  }
}

LogSink::~LogSink() {
  // Both calls return only once no Cyclone thread uses the old sink any more.
  if (trace_) {
    dds_set_trace_sink(nullptr, nullptr);
    dds_set_log_mask(DDS_LOG_MASK);
  }
  dds_set_log_sink(nullptr, nullptr);
}

void LogSink::deliver(void* self, const dds_log_data_t* data) {
  if (data == nullptr || data->message == nullptr) return;
  std::string_view text(data->message, data->size);  // Cyclone's header (time, thread) is before it
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
  static_cast<LogSink*>(self)->fn_(LogLine{data->priority, data->domid, text});
}

}  // namespace armtrack::dds
