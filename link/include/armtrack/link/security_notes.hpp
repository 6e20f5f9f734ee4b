#pragma once
// Cyclone's own words about DDS Security are not enough for the person reading a log ("Not Allowed By
// Security", "certificate verify failed" with no name). This catches Cyclone's log (dds::LogSink) and
// says each refusal in plain words, with the participant's subject name where it is known; every
// other Cyclone warning is passed on as it is.
#include <armtrack/dds/log.hpp>

#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace armtrack::link {

class SecurityNotes {
 public:
  using Say = std::function<void(const std::string&)>;
  /// Catches Cyclone's log for this process. `bundle` is this participant's PKI bundle ("" when
  /// security is off): its certificate names this side in the messages.
  SecurityNotes(Say say, const std::string& bundle);
  ~SecurityNotes();
  SecurityNotes(const SecurityNotes&) = delete;
  SecurityNotes& operator=(const SecurityNotes&) = delete;

  /// This participant's subject name ("" without security or certificate).
  const std::string& own_subject() const { return own_subject_; }
  /// A failed DDS call (its exception text) in plain words, with what Cyclone logged just before.
  std::string explain(const std::string& error) const;
  /// Refusals said so far.
  std::size_t refusals() const;
  /// Plain words for one Cyclone line, or "" when it is no refusal (exposed for the tests).
  static std::string translate(const std::string& line, const std::map<std::string, std::string>& subjects);

 private:
  void on_line(const dds::LogLine& line);
  Say say_;
  std::string own_subject_, own_permissions_until_;
  mutable std::mutex mutex_;
  std::deque<std::string> recent_;               // the last Cyclone lines, for explain()
  std::map<std::string, std::string> subjects_;  // participant GUID prefix -> subject (from discovery)
  std::size_t refusals_ = 0;
  std::map<std::string, std::pair<std::chrono::steady_clock::time_point, std::size_t>>
      said_;  // words -> last, since
  std::unique_ptr<dds::LogSink> sink_;
};

}  // namespace armtrack::link
