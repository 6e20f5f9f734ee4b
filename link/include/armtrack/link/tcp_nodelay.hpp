#pragma once
// TCP_NODELAY on the WAN's TCP connections that Cyclone DDS opens itself.
//
// Cyclone 0.10.2 leaves Nagle's algorithm on for the TCP connections it makes as a client (traced with
// strace: no setsockopt(TCP_NODELAY) on the home's connection, with or without <TCP><NoDelay>), and it
// has no hook to reach its sockets. Over a WAN that costs the live stream most of a round trip: a small
// write waits until what was sent before is acknowledged, so live ArmStates left the home coalesced
// into full segments, 35 ms late at the median over a 40 ms link (captured at the home's NAT). The
// link's process finds those sockets among its own descriptors and sets the option; it is called again
// every second, since Cyclone reconnects after an outage with a new socket.
#include <cstddef>

namespace armtrack::link {

/// Sets TCP_NODELAY on every TCP socket of this process whose local or remote port is `port` and that
/// has Nagle on. Returns how many it set. Harmless on anything else (a descriptor that is not a
/// socket, or one closed meanwhile, is left alone).
std::size_t set_tcp_nodelay_on_port(int port);

/// TCP_NODELAY on one socket of our own (the guard's). Returns whether it was set.
bool set_tcp_nodelay(int fd);

}  // namespace armtrack::link
