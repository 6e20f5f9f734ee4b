#pragma once
// What the link's netns test and armtrack-bench-link do alike on a Testbed: start armtrack hospital
// and armtrack home in their namespaces, read the hospital's status file and delay log, compare a
// home's store with the hospital's stream by stream, search a capture of the WAN for what must not be
// there in clear.
#include "testbed.hpp"

#include <armtrack/live/process.hpp>
#include <armtrack/store/replication.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace armtrack::wanemu {

using Process = std::unique_ptr<live::Child>;

/// build/bin (beside this executable) / armtrack-NAME.
std::string bin(const std::string& name);
/// A loopback-only Cyclone configuration with its own domain id, written to `path`; its URI.
std::string bus_config(const std::string& path, int domain);
/// `argv` run with `env` set (through /usr/bin/env, which execs it: the pid is the command's).
Process start(const std::string& name, std::vector<std::string> argv, const std::string& log,
              const std::map<std::string, std::string>& env = {});
/// armtrack home as the test and the benchmark run it in a home namespace: one simulated circle session
/// of `session_s` s into `dir`/home.db (logs in `dir`), sent to the hospital (Testbed::kHospitalIp:port),
/// exiting when the hospital has every session (exit 1 after `send_timeout_s`).
std::vector<std::string> home_command(const std::string& patient, const std::string& bundle, int port,
                                      const std::string& dir, double session_s, int seed, int send_timeout_s);
/// Polls `ok` every 200 ms for up to `timeout`; true as soon as it holds.
bool wait_until(const std::function<bool()>& ok, std::chrono::milliseconds timeout);
std::string read_file(const std::string& path);

/// The hospital's status file (an empty object while there is none) and one patient's entry in it
/// (an empty object while absent).
nlohmann::json status(const std::string& file);
nlohmann::json patient_status(const std::string& file, const std::string& patient);

/// Every session of a store: session id -> its streams' digests (rows, checksum; none while open).
std::map<std::string, std::vector<store::StreamDigest>> digests(const std::string& db);
/// What differs between a home's store and the hospital's copy, one line per difference (empty: the
/// hospital has every session of the home, identical, stream by stream).
std::vector<std::string> differences(const std::string& home_db, const std::string& hospital_db);

/// Rows a store holds of the open or newest session of `patient` (every stream), or -1.
std::int64_t session_rows(const std::string& db, const std::string& patient,
                          const std::string& session_id = {});
/// The id of the newest session of `patient` in a store ("" when none).
std::string newest_session(const std::string& db, const std::string& patient);

/// Live delays (ms) of `patient` in the hospital's delay log, received outside the `excluded` wall-clock
/// windows [from_ns, to_ns).
std::vector<double> delays(const std::string& delay_log, const std::string& patient,
                           const std::vector<std::pair<std::int64_t, std::int64_t>>& excluded = {});
/// The p-quantile of `v` (nearest rank); NaN when empty.
double percentile(std::vector<double> v, double p);

/// True when the file holds `needle` anywhere.
bool file_contains(const std::string& path, const std::string& needle);

}  // namespace armtrack::wanemu
