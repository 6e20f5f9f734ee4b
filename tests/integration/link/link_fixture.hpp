#pragma once
// What the link's integration tests share beside tools/wanemu/scenario.hpp (which the benchmark uses
// too): a free port, shell commands checked by the test, a store compared with the hospital's copy.
#include <gtest/gtest.h>

#include <string>

#include "scenario.hpp"

namespace armtrack::link::testing {

using wanemu::bin;
using wanemu::bus_config;
using wanemu::patient_status;
using wanemu::Process;
using wanemu::read_file;
using wanemu::start;
using wanemu::status;

/// A TCP port nothing listens on now (asked of the OS).
int free_port();
/// Runs `cmd` (a shell command); its output; the test fails when its exit status is not `expect_rc`.
std::string run(const std::string& cmd, int expect_rc = 0);
/// Polls `ok` for up to `timeout`.
bool wait_until(const std::function<bool()>& ok, std::chrono::seconds timeout);
/// The test fails unless every session of `home_db` is in `hospital_db`, identical stream by stream.
void expect_identical(const std::string& home_db, const std::string& hospital_db);

}  // namespace armtrack::link::testing
