#pragma once
// Child processes for tools that start nodes (armtrack demo, the live benchmark): spawn with an
// argv, ask to stop (SIGINT, then SIGKILL after a grace period), reap. POSIX.
#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace armtrack::live {

class Child {
 public:
  /// Starts argv[0] (a path) with argv; stdout/stderr go to `log_path` when not empty. Throws
  /// std::runtime_error when it cannot be started.
  Child(std::string name, const std::vector<std::string>& argv, const std::string& log_path = {});
  ~Child();  ///< stops it (SIGINT, 3 s grace, SIGKILL) if still running
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  /// True while the process has not exited (reaps it when it has).
  bool running();
  /// Exit code, 128+signal when killed, -1 while running.
  int exit_code() const { return exit_code_; }
  void signal(int sig) const;
  /// SIGINT, waits up to `grace`, then SIGKILL; returns the exit code.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  /// Waits up to `timeout` for the process to exit by itself; the exit code or -1.
  int wait(std::chrono::milliseconds timeout);
  /// CPU time (user + system) the process has used so far, s; -1 when unknown.
  double cpu_seconds() const;

 private:
  std::string name_;
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

/// The directory of the running executable (build/bin).
std::string self_dir();

/// For benchmarks run by hand: when CYCLONEDDS_URI is not set, points it at the project's
/// loopback-only configuration (config/cyclonedds-loopback.xml beside the build), so that their
/// DDS traffic stays on lo like the tests'. A set CYCLONEDDS_URI is left alone.
void default_to_loopback_config();

}  // namespace armtrack::live
