#pragma once
// The Cyclone DDS configuration of the link's own WAN domain, created beside the local bus in the
// same process (dds::Domain). Measured here (FACTS.md and README "Home to hospital"): UDP peers cannot
// cross a home's NAT, Cyclone's TCP transport can, the home connecting out; no multicast anywhere.
// DDS Security authenticates, encrypts and enforces each home's permissions on top.
#include <cstdint>
#include <string>

namespace armtrack::link {

/// The PKI files of one participant, as `armtrack pki` writes them into a bundle folder.
struct Bundle {
  std::string dir;  ///< folder holding the files below
  std::string identity_ca() const { return dir + "/identity_ca.pem"; }
  std::string permissions_ca() const { return dir + "/permissions_ca.pem"; }
  std::string governance() const { return dir + "/governance.p7s"; }
  std::string certificate() const { return dir + "/cert.pem"; }
  std::string private_key() const { return dir + "/key.pem"; }
  std::string permissions() const { return dir + "/permissions.p7s"; }
  std::string crl() const { return dir + "/crl.pem"; }  ///< optional (revoked homes)
  /// "" when every file a participant needs is there and readable, else which is missing.
  std::string problem() const;
};

/// What both ends of the link configure alike.
struct WanOptions {
  std::int64_t domain = 77;  ///< DDS domain id of the link (not the local bus's)
  bool security = true;      ///< DDS Security; false only to measure what it costs
  std::string bundle;        ///< PKI bundle folder (armtrack pki)
  std::string interface;     ///< network interface for DDS ("" = Cyclone's choice)
  double lease_s = 10.0;     ///< participant lease: a peer silent this long is gone
  std::string trace;         ///< Cyclone trace categories (debugging), "" = none
  std::string trace_file;    ///< where the trace goes ("" = the log sink)
};

/// The home's domain: TCP without a listener (it connects out to the hospital through its NAT).
std::string home_domain_xml(const WanOptions& o, const std::string& hospital_host, int hospital_port);
/// The hospital's domain: a TCP listener on 127.0.0.1:`internal_port`, behind the guard
/// (link/guard.hpp), which alone faces the network.
std::string hospital_domain_xml(const WanOptions& o, int internal_port);

}  // namespace armtrack::link
