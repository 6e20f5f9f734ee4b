#include <armtrack/link/wan_config.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>

namespace armtrack::link {

namespace {

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

// Cyclone reads "file:" + an absolute path (a bare path fails, FACTS.md).
std::string file_uri(const std::string& path) {
  return "file:" + xml_escape(std::filesystem::absolute(path).lexically_normal().string());
}

std::string security_xml(const WanOptions& o) {
  if (!o.security) return {};
  const Bundle b{o.bundle};
  std::string crl;
  if (std::filesystem::exists(b.crl())) crl = "<CRL>" + file_uri(b.crl()) + "</CRL>";
  // The builtin plugins load by their default names (FACTS.md): no <Library> elements.
  return "<Security><Authentication><IdentityCA>" + file_uri(b.identity_ca()) +
         "</IdentityCA><IdentityCertificate>" + file_uri(b.certificate()) +
         "</IdentityCertificate><PrivateKey>" + file_uri(b.private_key()) + "</PrivateKey>" + crl +
         // The identity token then names the certificate and its CA (pseudonymous: home-LINKID), so that
         // the hospital can say which home failed to authenticate, whichever side checked.
         "<IncludeOptionalFields>true</IncludeOptionalFields></"
         "Authentication><AccessControl><PermissionsCA>" +
         file_uri(b.permissions_ca()) + "</PermissionsCA><Governance>" + file_uri(b.governance()) +
         "</Governance><Permissions>" + file_uri(b.permissions()) +
         "</Permissions></AccessControl><Cryptographic/></Security>";
}

std::string general_xml(const WanOptions& o) {
  const std::string iface = o.interface.empty()
                                ? "<NetworkInterface autodetermine=\"true\"/>"
                                : "<NetworkInterface name=\"" + xml_escape(o.interface) + "\"/>";
  // Messages of at most 16 kB: a batch never holds the live stream behind it for long on a slow uplink
  // (16 kB take 64 ms on 2 Mbit/s); fragments as large as that keep the per-fragment overhead small.
  return "<General><Interfaces>" + iface +
         "</Interfaces><AllowMulticast>false</AllowMulticast><Transport>tcp</Transport>"
         "<MaxMessageSize>16384B</MaxMessageSize><FragmentSize>16000B</FragmentSize></General>";
}

std::string tracing_xml(const WanOptions& o) {
  if (o.trace.empty()) return {};
  return "<Tracing><Category>" + xml_escape(o.trace) + "</Category>" +
         (o.trace_file.empty() ? "" : "<OutputFile>" + xml_escape(o.trace_file) + "</OutputFile>") +
         "</Tracing>";
}

std::string lease_xml(const WanOptions& o) {
  char b[64];
  std::snprintf(b, sizeof b, "<LeaseDuration>%.3fs</LeaseDuration>", o.lease_s);
  return b;
}

}  // namespace

std::string Bundle::problem() const {
  for (const auto& f :
       {identity_ca(), permissions_ca(), governance(), certificate(), private_key(), permissions()})
    if (::access(f.c_str(), R_OK) != 0)
      return f +
             " is missing or unreadable (a bundle from `armtrack pki enroll` or `armtrack pki init` has it)";
  return {};
}

std::string home_domain_xml(const WanOptions& o, const std::string& hospital_host, int hospital_port) {
  // No listener (Port -1): the home only connects out. The hospital's advertised address is that of
  // its internal listener: use the address this connection goes to instead (AlwaysUsePeeraddr).
  return "<CycloneDDS><Domain Id=\"" + std::to_string(o.domain) + "\">" + general_xml(o) +
         "<TCP><Port>-1</Port><AlwaysUsePeeraddrForUnicast>true</AlwaysUsePeeraddrForUnicast></TCP>"
         "<Discovery><ParticipantIndex>none</ParticipantIndex><Peers><Peer address=\"" +
         xml_escape(hospital_host) + ":" + std::to_string(hospital_port) + "\"/></Peers>" + lease_xml(o) +
         "</Discovery>" + security_xml(o) + tracing_xml(o) + "</Domain></CycloneDDS>";
}

std::string hospital_domain_xml(const WanOptions& o, int internal_port) {
  // Homes sit behind NATs: their advertised addresses are unreachable, the connection they opened is
  // how to reach them (AlwaysUsePeeraddr). No peers of its own.
  WanOptions local = o;
  local.interface = "lo";
  return "<CycloneDDS><Domain Id=\"" + std::to_string(o.domain) + "\">" + general_xml(local) + "<TCP><Port>" +
         std::to_string(internal_port) +
         "</Port><AlwaysUsePeeraddrForUnicast>true</AlwaysUsePeeraddrForUnicast></TCP>"
         "<Discovery><ParticipantIndex>none</ParticipantIndex>" +
         lease_xml(o) + "</Discovery>" + security_xml(o) + tracing_xml(o) + "</Domain></CycloneDDS>";
}

}  // namespace armtrack::link
