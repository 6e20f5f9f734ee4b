#pragma once
// What the link's integration tests share: the PKI, the hospital's own bus, starting armtrack home and
// armtrack hospital, waiting on the hospital's status file, and comparing a home's store with the
// hospital's, stream by stream (row counts and checksums, store/replication.hpp).
#include <gtest/gtest.h>
#include <armtrack/live/process.hpp>
#include <armtrack/store/replication.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace armtrack::link::testing {

/// build/bin/armtrack-NAME.
std::string bin(const std::string& name);
/// A TCP port nothing listens on now (asked of the OS).
int free_port();
/// A loopback-only Cyclone configuration with its own domain id, written to `path`; its URI.
std::string bus_config(const std::string& path, int domain);
/// Runs `cmd` (a shell command); its output, and asserts its exit status.
std::string run(const std::string& cmd, int expect_rc = 0);

/// Polls `ok` every 200 ms for up to `timeout`; true as soon as it holds.
bool wait_until(const std::function<bool()>& ok, std::chrono::seconds timeout);
/// The hospital's status file (empty object while there is none).
nlohmann::json status(const std::string& file);
/// The status entry of one patient (an empty object while absent).
nlohmann::json patient_status(const std::string& file, const std::string& patient);

/// Every session of a store: session id -> its streams' digests (rows, checksum).
std::map<std::string, std::vector<store::StreamDigest>> digests(const std::string& db);
/// Asserts that every session of `home_db` is in `hospital_db` with the same rows and checksums.
void expect_identical(const std::string& home_db, const std::string& hospital_db);

/// A process whose log is kept in a file, stopped (SIGINT, then SIGKILL) by its destructor.
using Process = std::unique_ptr<live::Child>;
Process start(const std::string& name, const std::vector<std::string>& argv, const std::string& log,
              const std::map<std::string, std::string>& env = {});
/// The text of a log file.
std::string read_file(const std::string& path);

}  // namespace armtrack::link::testing
