#pragma once
// Internal: the Server-Sent Events stream of one patient's live arm (text/event-stream).
//  - one event per arm state, id "SESSION/TRACK/SEQ" (TRACK c = causal, l = lagged), so that a
//    browser that reconnects sends Last-Event-ID and gets every state it missed from the hub's ring;
//  - "status" about once a second: online / offline since, the QoS state of each track, the nodes'
//    reports (the home link's among them);
//  - "reset" when the shown track or session changes; "gap" when the ring no longer held what a
//    reconnecting browser missed; "end" when the sign-in ended (the page stops reconnecting).
// The stream re-checks the sign-in and the assignment every live_recheck, and closes after
// live_max_duration (the browser reconnects at once and resumes).
#include <armtrack/portal/app.hpp>
#include <armtrack/portal/parse.hpp>

#include <mutex>

namespace armtrack::portal::detail {

using portal::parse_event_id;  // parse.hpp: the Last-Event-ID header is outside input
using portal::StreamCursor;
std::string event_id(const LiveSample& s);
/// One arm state as the event's JSON.
std::string sample_json(const LiveSample& s);
/// The status event's JSON.
std::string status_json(const LiveStatus& s, std::int64_t now_ns);
/// Plain words for a tracking mode (ArmState flags).
const char* mode_text(std::uint32_t flags);

class LiveStream final : public EventStream {
 public:
  LiveStream(App& app, std::string patient, std::int64_t account_id, std::string token_hash,
             StreamCursor resume);
  void start(std::function<void()> wake) override;
  std::string poll() override;
  bool finished() const override;
  void stop() override;

 private:
  App& app_;
  LiveHub& hub_;
  std::string patient_;
  std::int64_t account_id_;
  std::string token_hash_;
  mutable std::mutex m_;
  StreamCursor cursor_;
  bool finished_ = false;
  int watch_ = 0;
  std::int64_t started_ns_ = 0, last_status_ns_ = 0, last_check_ns_ = 0;
};

}  // namespace armtrack::portal::detail
