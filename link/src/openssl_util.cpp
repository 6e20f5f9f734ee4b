#include "openssl_util.hpp"

#include <fcntl.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace armtrack::link::pki::detail {

namespace {

[[noreturn]] void fail(const std::string& what) {
  std::string why;
  for (unsigned long e = ERR_get_error(); e != 0; e = ERR_get_error()) {
    char b[256];
    ERR_error_string_n(e, b, sizeof b);
    why += (why.empty() ? "" : "; ") + std::string(b);
  }
  throw PkiError(what + (why.empty() ? "" : " (OpenSSL: " + why + ")"));
}

struct FreeBio {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
using Bio = std::unique_ptr<BIO, FreeBio>;

Bio file_bio(const std::string& path, const char* mode) {
  Bio b(BIO_new_file(path.c_str(), mode));
  if (!b) fail("cannot open " + path + ": " + std::strerror(errno));
  return b;
}

void set_name(X509_NAME* n, const Name& name) {
  auto add = [&](const char* field, const std::string& v) {
    if (v.empty()) return;
    if (!X509_NAME_add_entry_by_txt(n, field, MBSTRING_UTF8,
                                    reinterpret_cast<const unsigned char*>(v.c_str()), -1, -1, 0))
      fail(std::string("cannot set ") + field + "=" + v);
  };
  add("O", name.organisation);
  add("OU", name.unit);
  add("CN", name.common);
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext || !X509_add_ext(cert, ext, -1)) fail(std::string("cannot add the extension ") + value);
  X509_EXTENSION_free(ext);
}

Cert make_cert(const Key& key, const Name& name, std::int64_t days, std::uint64_t serial) {
  Cert c(X509_new());
  if (!c) fail("cannot make a certificate");
  X509_set_version(c.get(), 2);
  ASN1_INTEGER_set_uint64(X509_get_serialNumber(c.get()), serial);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), -3600);  // an hour of clock skew between hosts
  X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(days * 86400));
  set_name(X509_get_subject_name(c.get()), name);
  X509_set_pubkey(c.get(), key.get());
  return c;
}

}  // namespace

Key new_key() {
  Key k(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  if (!k) fail("cannot make an EC P-256 key");
  return k;
}

Cert new_ca(const Key& key, const Name& name, std::int64_t days, std::uint64_t serial) {
  Cert c = make_cert(key, name, days, serial);
  X509_set_issuer_name(c.get(), X509_get_subject_name(c.get()));
  add_ext(c.get(), c.get(), NID_basic_constraints, "critical,CA:TRUE");
  add_ext(c.get(), c.get(), NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  add_ext(c.get(), c.get(), NID_subject_key_identifier, "hash");
  if (!X509_sign(c.get(), key.get(), EVP_sha256())) fail("cannot sign the CA certificate");
  return c;
}

Cert new_leaf(const Key& key, const Name& name, std::int64_t days, std::uint64_t serial, const Cert& ca,
              const Key& ca_key) {
  Cert c = make_cert(key, name, days, serial);
  X509_set_issuer_name(c.get(), X509_get_subject_name(ca.get()));
  add_ext(c.get(), ca.get(), NID_basic_constraints, "critical,CA:FALSE");
  add_ext(c.get(), ca.get(), NID_key_usage, "critical,digitalSignature,keyAgreement");
  if (!X509_sign(c.get(), ca_key.get(), EVP_sha256())) fail("cannot sign the certificate of " + name.common);
  return c;
}

Crl new_crl(const Cert& ca, const Key& ca_key, const std::vector<std::uint64_t>& revoked, std::int64_t days) {
  Crl crl(X509_CRL_new());
  if (!crl) fail("cannot make a CRL");
  X509_CRL_set_version(crl.get(), 1);
  X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca.get()));
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> now(X509_gmtime_adj(nullptr, 0), ASN1_TIME_free),
      next(X509_gmtime_adj(nullptr, static_cast<long>(days * 86400)), ASN1_TIME_free);
  X509_CRL_set1_lastUpdate(crl.get(), now.get());
  X509_CRL_set1_nextUpdate(crl.get(), next.get());
  for (std::uint64_t s : revoked) {
    X509_REVOKED* r = X509_REVOKED_new();
    ASN1_INTEGER* serial = ASN1_INTEGER_new();
    ASN1_INTEGER_set_uint64(serial, s);
    X509_REVOKED_set_serialNumber(r, serial);
    X509_REVOKED_set_revocationDate(r, now.get());
    X509_CRL_add0_revoked(crl.get(), r);
    ASN1_INTEGER_free(serial);
  }
  X509_CRL_sort(crl.get());
  if (!X509_CRL_sign(crl.get(), ca_key.get(), EVP_sha256())) fail("cannot sign the CRL");
  return crl;
}

void write_key(const std::string& path, const Key& key) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) fail("cannot create " + path + ": " + std::strerror(errno));
  ::fchmod(fd, 0600);
  ::close(fd);
  Bio b = file_bio(path, "w");
  if (!PEM_write_bio_PrivateKey(b.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr))
    fail("cannot write " + path);
}

void write_cert(const std::string& path, const Cert& cert) {
  Bio b = file_bio(path, "w");
  if (!PEM_write_bio_X509(b.get(), cert.get())) fail("cannot write " + path);
}

void write_crl(const std::string& path, const Crl& crl) {
  Bio b = file_bio(path, "w");
  if (!PEM_write_bio_X509_CRL(b.get(), crl.get())) fail("cannot write " + path);
}

Key read_key(const std::string& path) {
  Bio b = file_bio(path, "r");
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) fail(path + " is not a PEM private key");
  return k;
}

Cert read_cert(const std::string& path) {
  Bio b = file_bio(path, "r");
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail(path + " is not a PEM certificate");
  return c;
}

void smime_sign(const std::string& text, const std::string& path, const Cert& ca, const Key& ca_key) {
  // As `openssl smime -sign -text`: detached (multipart/signed), a text/plain part, streamed.
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  std::unique_ptr<PKCS7, decltype(&PKCS7_free)> p7(
      PKCS7_sign(ca.get(), ca_key.get(), nullptr, in.get(), flags), PKCS7_free);
  if (!p7) fail("cannot sign " + path);
  Bio out = file_bio(path, "w");
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags)) fail("cannot write " + path);
}

std::uint32_t subject_hash_prefix(const Name& name) {
  std::unique_ptr<X509_NAME, decltype(&X509_NAME_free)> n(X509_NAME_new(), X509_NAME_free);
  set_name(n.get(), name);
  unsigned char* der = nullptr;
  const int len = i2d_X509_NAME(n.get(), &der);
  if (len <= 0) fail("cannot encode the name " + name.common);
  unsigned char h[32];
  unsigned int hl = 0;
  EVP_Digest(der, static_cast<std::size_t>(len), h, &hl, EVP_sha256(), nullptr);
  OPENSSL_free(der);
  return std::uint32_t{h[0]} << 24 | std::uint32_t{h[1]} << 16 | std::uint32_t{h[2]} << 8 | h[3];
}

std::string subject_of(const Cert& cert) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(cert.get()), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::uint64_t serial_of(const Cert& cert) {
  std::uint64_t v = 0;
  ASN1_INTEGER_get_uint64(&v, X509_get0_serialNumber(cert.get()));
  return v;
}

std::uint64_t random_serial() {
  std::uint64_t v = 0;
  if (RAND_bytes(reinterpret_cast<unsigned char*>(&v), sizeof v) != 1) fail("no random serial number");
  return (v >> 1) | 1;  // positive, never 0
}

void write_text(const std::string& path, const std::string& text, unsigned mode) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw PkiError("cannot write " + path + ": " + std::strerror(errno));
  out.close();
  ::chmod(path.c_str(), mode);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PkiError("cannot read " + path + ": " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace armtrack::link::pki::detail
