#include "status.hpp"

#include <armtrack/dds/clock.hpp>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

namespace armtrack::hospital {

void write_status(const std::string& file, std::uint64_t epoch,
                  const std::vector<link::PatientSnapshot>& patients, const std::string& extra_json) {
  nlohmann::json j;
  j["t_ns"] = dds::now_ns();
  j["epoch"] = epoch;
  j["extra"] = nlohmann::json::parse(extra_json, nullptr, false);
  auto& arr = j["patients"] = nlohmann::json::array();
  for (const auto& p : patients)
    arr.push_back({{"patient", p.patient},
                   {"state", link::to_string(p.state)},
                   {"status", p.status},
                   {"outstanding", p.copy.outstanding},
                   {"sessions_catching_up", p.copy.sessions_catching_up},
                   {"sessions_completed", p.copy.sessions_completed},
                   {"rows_stored", p.copy.rows_stored},
                   {"batches", p.copy.batches},
                   {"batch_payload_bytes", p.copy.payload_bytes},
                   {"live_arm", p.live_arm},
                   {"live_health", p.live_health},
                   {"deadline_missed", p.deadline_missed},
                   {"refusals", p.refusals},
                   {"over_limit", p.over_limit},
                   {"delay_p50_ms", p.delay_p50_ms},
                   {"delay_p99_ms", p.delay_p99_ms},
                   {"delay_max_ms", p.delay_max_ms},
                   {"delay_samples", p.delay_samples},
                   {"last_heard_ns", p.last_heard_ns}});
  const std::string tmp = file + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump(1) << "\n";
  }
  std::rename(tmp.c_str(), file.c_str());
}

}  // namespace armtrack::hospital
