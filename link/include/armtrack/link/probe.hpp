#pragma once
// Whether the hospital's port answers, before Cyclone is asked to connect: Cyclone 0.10's TCP
// connect blocks the thread that sends (up to the kernel's SYN retries, about 2 minutes, while a link
// is down), so the home only starts its WAN domain once a plain connect succeeds.
#include <chrono>
#include <string>

namespace armtrack::link {

/// "" when a TCP connection to host:port opens within `timeout` (it is closed at once), else why not
/// in plain words ("connection refused", "no answer within 2 s", "no such host").
std::string tcp_probe(const std::string& host, int port, std::chrono::milliseconds timeout);

}  // namespace armtrack::link
