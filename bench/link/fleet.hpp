#pragma once
// armtrack-bench-link --homes N --home-namespaces M: N homes, each a real `armtrack home`, M network
// namespaces of them behind their NAT routers, into one `armtrack hospital`.
#include <cstdint>
#include <string>

namespace armtrack::bench_link {

struct FleetOptions {
  std::int64_t homes = 20;      // homes in all
  std::int64_t namespaces = 4;  // home namespaces (homes / namespaces in each, behind one NAT)
  double session = 90.0;        // s of each home's session
  double stagger = 0.5;         // s between two homes' starts
  double delay_ms = 40.0, jitter_ms = 10.0, loss = 0.02, uplink_kbit = 2000.0;  // per home
};

/// Runs the fleet in a testbed of its own under `dir`; prints the figures; 0 when every target is
/// met, 1 when one is missed. Throws when it cannot run.
int run_fleet(const FleetOptions& o, const std::string& dir);

}  // namespace armtrack::bench_link
