#pragma once
// The hospital's PKI for DDS Security (issue #14), with OpenSSL: its identity CA and permissions CA,
// the governance (discovery, liveliness and data encrypted, unauthenticated participants refused),
// the hospital's own identity, and for each enrolled home an identity and signed permissions that let
// it publish its own patient's partition only, read nothing but the hospital's answers to it, for a
// validity period. Revocation is a CRL (Cyclone 0.10.2's builtin authentication checks one), plus the
// home leaves the hospital's enrolled list at once.
//
// Layout of a PKI folder (armtrack pki init):
//   ca/           identity_ca.pem, identity_ca_key.pem, permissions_ca.pem, permissions_ca_key.pem,
//                 crl.pem  (the keys are the hospital's secrets: mode 0600, never copied anywhere)
//   governance.xml, governance.p7s
//   hospital/     the hospital's bundle (wan_config.hpp's Bundle: certificates, key, signed documents)
//   homes/CODE/   one bundle per enrolled home, to install at that home; `revoked` marks a revoked one
//
// Nothing that travels in clear names the patient: a DDS Security handshake sends the certificate and
// the permissions document unencrypted, so a home is known on the WAN by a random link id (its
// certificate's CN is home-ID, its partition home.ID); the hospital maps it to the patient code.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace armtrack::link::pki {

/// A PKI operation that could not be done, in plain words (what, which file, what to do).
class PkiError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The topics each side may use, exactly as the permissions list them.
inline constexpr const char* kHomePublishes[] = {"armtrack/link/batch", "armtrack/arm_state",
                                                 "armtrack/node_health", "armtrack/session_info"};
inline constexpr const char* kHospitalPublishes[] = {"armtrack/link/ack"};

struct InitOptions {
  std::string dir;                        ///< PKI folder to create (must not hold a PKI already)
  std::int64_t domain = 77;               ///< the link's DDS domain id (governance and permissions)
  std::string organisation = "armtrack";  ///< O= of every certificate
  std::int64_t ca_days = 3650;            ///< validity of the CAs and the CRL
  std::int64_t days = 365;                ///< validity of the hospital's identity and permissions
};
/// Creates the CAs, the governance, an empty CRL and the hospital's bundle. Throws PkiError.
void init(const InitOptions& o);

struct EnrollOptions {
  std::string dir;          ///< the PKI folder
  std::string patient;      ///< pseudonymous patient code of the home
  std::int64_t days = 365;  ///< validity of the home's certificate and permissions from now
  /// Explicit validity of the permissions (UTC "YYYY-MM-DDTHH:MM:SS"); empty = now .. now + days.
  std::string not_before, not_after;
};
/// Issues (or re-issues: a renewal) a home's bundle in homes/CODE; returns that folder. A revoked
/// home is enrolled again only after its `revoked` mark is removed by hand. Throws PkiError.
std::string enroll(const EnrollOptions& o);

/// Revokes a home: its certificate goes into the CRL (the hospital's bundle too), its folder is
/// marked. The running hospital picks it up within seconds. Throws PkiError.
void revoke(const std::string& dir, const std::string& patient);

struct Enrollment {
  std::string patient;
  std::string link_id;            ///< the home's name on the WAN
  std::string subject;            ///< of its certificate
  std::string permissions_until;  ///< not_after of its permissions
  bool revoked = false;
  bool expired = false;  ///< permissions past not_after
};
/// Every home of the PKI folder.
std::vector<Enrollment> list(const std::string& dir);
/// The patients the hospital serves: enrolled and not revoked.
std::vector<std::string> enrolled_patients(const std::string& dir);

/// The link id of a bundle (its file link-id); "" when it has none.
std::string link_id_of(const std::string& bundle_dir);
/// The WAN partition of a home: "home.LINKID".
std::string wan_partition(const std::string& link_id);

/// Subject name of a certificate in the form the permissions use (RFC 2253, "CN=..,OU=..,O=..").
std::string certificate_subject(const std::string& cert_pem);
/// not_after of a permissions document (signed .p7s or its .xml); "" when not found.
std::string permissions_not_after(const std::string& permissions_file);
/// UTC now + `seconds`, as the permissions write it: "YYYY-MM-DDTHH:MM:SS".
std::string utc_text(std::int64_t seconds_from_now);

}  // namespace armtrack::link::pki
