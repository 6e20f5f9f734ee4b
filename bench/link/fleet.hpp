#pragma once
// armtrack-bench-link --homes N --home-namespaces M: N homes, each a real `armtrack home`, M network
// namespaces of them behind their NAT routers, into one `armtrack hospital`.
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "testbed.hpp"

namespace armtrack::bench_link {

struct FleetOptions {
  std::int64_t homes = 20;      // homes in all
  std::int64_t namespaces = 4;  // home namespaces (homes / namespaces in each, behind one NAT)
  double session = 90.0;        // s of each home's session
  double stagger = 0.5;         // s between two homes' starts
  double delay_ms = 40.0, jitter_ms = 10.0, loss = 0.02, uplink_kbit = 2000.0;  // per home
};

/// The wall clock (ns since the epoch), and the seconds since t0 of it.
inline std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
inline double since_s(std::int64_t t0) { return static_cast<double>(wall_ns() - t0) * 1e-9; }
/// Runs a shell command; throws with its output when it fails.
inline void must(const std::string& cmd) {
  int rc = 0;
  const std::string out = wanemu::Testbed::shell(cmd, &rc);
  if (rc != 0) throw std::runtime_error("'" + cmd + "' failed: " + out);
}

/// Runs the fleet in a testbed of its own under `dir`; prints the figures; 0 when every target is
/// met, 1 when one is missed. Throws when it cannot run.
int run_fleet(const FleetOptions& o, const std::string& dir);

}  // namespace armtrack::bench_link
