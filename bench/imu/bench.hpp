#pragma once
#include <string>

namespace armtrack::bench_imu {

/// Prints the orientation table on the three BROAD trials; returns the number of missed targets
/// (or -1 when the data cannot be read).
int run_orientation(const std::string& broad_dir, bool sweep);
/// Prints the decoding throughput; returns the number of missed targets.
int run_decode();
/// Runs armtrack-imu-node on a candump replay and prints its CPU share; returns missed targets.
int run_node_cpu();

}  // namespace armtrack::bench_imu
