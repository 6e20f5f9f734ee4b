#pragma once
// Login throttling per account, pure (the clock is passed in): OWASP ASVS 4.0 2.2.1.
//  - The first `free_failures` failures cost nothing.
//  - After that, each failure makes the account wait before the next password is even looked at:
//    base_delay, then twice as long after each further failure (1, 2, 4, 8, 16 s by default).
//  - At `lock_after` failures the account is locked for lock_duration; afterwards the count stands
//    at free_failures, so that each further failure delays again and the next run locks again.
//  - Whatever the above allows, at most max_evaluations_per_hour passwords are checked per account
//    in any 60 minutes (a sliding log of evaluation times).
// A success resets the failures (not the hourly log).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace armtrack::portal {

struct ThrottleOptions {
  int free_failures = 5;                        ///< failures before delays start
  std::chrono::milliseconds base_delay{1000};   ///< delay after failure number free_failures
  int lock_after = 10;                          ///< failures that lock the account
  std::chrono::seconds lock_duration{15 * 60};  ///< how long a lock lasts
  int max_evaluations_per_hour = 100;           ///< passwords checked per account per hour
};

struct ThrottleState {
  int failures = 0;                       ///< consecutive failed evaluations
  std::int64_t next_allowed_ns = 0;       ///< no evaluation before (the growing delay)
  std::int64_t locked_until_ns = 0;       ///< locked before this time
  std::vector<std::int64_t> evaluations;  ///< times of the evaluations of the last hour
};

enum class Gate {
  kEvaluate,     ///< look at the password
  kWait,         ///< refused unseen: in the growing delay
  kLocked,       ///< refused unseen: temporarily locked
  kHourlyLimit,  ///< refused unseen: max_evaluations_per_hour reached
};

struct GateResult {
  Gate gate = Gate::kEvaluate;
  std::int64_t retry_after_ns = 0;  ///< when a refused attempt may be tried again
};

/// May a password be evaluated for this account now?
GateResult throttle_gate(const ThrottleState& state, std::int64_t now_ns,
                         const ThrottleOptions& options = {});
/// Records one evaluation and its outcome.
void throttle_record(ThrottleState& state, bool success, std::int64_t now_ns,
                     const ThrottleOptions& options = {});

/// Text form for the index ("failures next locked t1 t2 ..."); from_text gives a fresh state for
/// text it cannot read.
std::string to_text(const ThrottleState& state);
ThrottleState throttle_from_text(const std::string& text);

}  // namespace armtrack::portal
