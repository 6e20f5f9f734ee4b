// armtrack-bench-imu: CAN decoding throughput, the orientation filter on the BROAD trials and the
// IMU node's CPU at 100 Hz.
// Prints every figure beside its target; exits non-zero when a target is missed.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "bench.hpp"

int main(int argc, char** argv) {
  std::string broad;
  bool sweep = false, only_decode = false, only_orient = false, only_node = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--broad" && i + 1 < argc)
      broad = argv[++i];
    else if (a == "--sweep")
      sweep = true;
    else if (a == "--decode-only")
      only_decode = true;
    else if (a == "--orientation-only")
      only_orient = true;
    else if (a == "--node-only")
      only_node = true;
    else {
      std::printf(
          "usage: armtrack-bench-imu [--broad DIR] [--sweep] [--decode-only|--orientation-only|--node-only]\n"
          "  --broad DIR  the BROAD trials (default $ARMTRACK_SHARED_DIR/data/broad, else "
          "../shared/data/broad)\n"
          "  --sweep      also print a small parameter sweep of the filter\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (broad.empty()) {
    const char* shared = std::getenv("ARMTRACK_SHARED_DIR");
    broad = std::string(shared ? shared : "../shared") + "/data/broad";
  }
  int missed = 0;
  if (!only_orient && !only_node) missed += armtrack::bench_imu::run_decode();
  if (!only_decode && !only_node) {
    const int m = armtrack::bench_imu::run_orientation(broad, sweep);
    if (m < 0) return 2;
    missed += m;
  }
  if (!only_decode && !only_orient) missed += armtrack::bench_imu::run_node_cpu();
  std::printf("\n%s: %d target(s) missed\n", missed ? "FAIL" : "PASS", missed);
  return missed ? 1 : 0;
}
