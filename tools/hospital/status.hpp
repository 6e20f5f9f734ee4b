#pragma once
// The hospital's status file: where each patient's link stands, as JSON, rewritten once a second
// (for scripts, tests and the benchmark; people read the log or `armtrack monitor`).
#include <armtrack/link/hospital_link.hpp>

#include <string>
#include <vector>

namespace armtrack::hospital {

/// Writes `file` (atomically: a temporary then a rename).
void write_status(const std::string& file, std::uint64_t epoch,
                  const std::vector<link::PatientSnapshot>& patients, const std::string& extra_json = "{}");

}  // namespace armtrack::hospital
