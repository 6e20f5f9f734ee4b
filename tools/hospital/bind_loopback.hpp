#pragma once
// Cyclone 0.10.2 binds its TCP listener to every address (INADDR_ANY, ddsi_tcp.c) and has no setting
// to choose one. The hospital's listener must be reachable by the guard on this host only, so this
// executable defines bind(): the dynamic linker finds it before libc's for every library's calls,
// and it binds that one port to 127.0.0.1 instead. listens_beyond_loopback() then checks the kernel's
// own list, so the hospital refuses to run should this ever stop working.
namespace armtrack::hospital {

/// From now on a bind of 0.0.0.0:`port` is made 127.0.0.1:`port` (0 = none).
void bind_loopback_only(int port);
/// True when some socket of this host listens on `port` on an address other than loopback.
bool listens_beyond_loopback(int port);

}  // namespace armtrack::hospital
