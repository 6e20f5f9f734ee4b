#pragma once
// Internal: what the PKI needs from OpenSSL 3, behind owners that free what they hold: EC P-256 keys,
// certificates (CA and leaf), a CRL, S/MIME signing (as `openssl smime -sign -text` does, which is
// what Cyclone's access control reads), reading them back. Every failure is a PkiError naming the file
// and OpenSSL's reason.
#include <armtrack/link/pki.hpp>

#include <openssl/evp.h>
#include <openssl/x509.h>

#include <memory>
#include <string>
#include <vector>

namespace armtrack::link::pki::detail {

struct FreeKey {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct FreeCert {
  void operator()(X509* c) const { X509_free(c); }
};
struct FreeCrl {
  void operator()(X509_CRL* c) const { X509_CRL_free(c); }
};
using Key = std::unique_ptr<EVP_PKEY, FreeKey>;
using Cert = std::unique_ptr<X509, FreeCert>;
using Crl = std::unique_ptr<X509_CRL, FreeCrl>;

/// A name "CN=..,OU=..,O=.." built from its parts (C first, as certificates order them).
struct Name {
  std::string organisation, unit, common;
};

Key new_key();
/// A self-signed CA certificate.
Cert new_ca(const Key& key, const Name& name, std::int64_t days, std::uint64_t serial);
/// A certificate for `key` signed by the CA.
Cert new_leaf(const Key& key, const Name& name, std::int64_t days, std::uint64_t serial, const Cert& ca,
              const Key& ca_key);
/// A CRL of the CA listing `revoked` serials, valid `days`.
Crl new_crl(const Cert& ca, const Key& ca_key, const std::vector<std::uint64_t>& revoked, std::int64_t days);

void write_key(const std::string& path, const Key& key);  ///< mode 0600
void write_cert(const std::string& path, const Cert& cert);
void write_crl(const std::string& path, const Crl& crl);
Key read_key(const std::string& path);
Cert read_cert(const std::string& path);

/// `text` signed with the CA's key as S/MIME (multipart/signed, text/plain), written to `path`.
void smime_sign(const std::string& text, const std::string& path, const Cert& ca, const Key& ca_key);

/// The first bytes of SHA-256 over the DER of the subject `name` would have in a certificate: what DDS
/// Security makes a participant's GUID prefix start with (Cyclone's authentication plugin).
std::uint32_t subject_hash_prefix(const Name& name);
std::string subject_of(const Cert& cert);
std::uint64_t serial_of(const Cert& cert);
/// A random 63-bit serial number.
std::uint64_t random_serial();

void write_text(const std::string& path, const std::string& text, unsigned mode = 0644);
std::string read_text(const std::string& path);

}  // namespace armtrack::link::pki::detail
