#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/rand.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <armtrack/portal/tls.hpp>

#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>

namespace armtrack::portal {

namespace {
template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;

void check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(std::string("making the self-signed certificate failed at ") + what);
}

void add_san(X509* x, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, x, x, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, NID_subject_alt_name, value);
  check(ext != nullptr, "subjectAltName");
  X509_add_ext(x, ext, -1);
  X509_EXTENSION_free(ext);
}

void write_pem(const std::filesystem::path& file, mode_t mode, const std::function<int(FILE*)>& write) {
  const auto tmp = file.string() + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + tmp);
  ::chmod(tmp.c_str(), mode);
  const bool ok = write(f) == 1;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + tmp);
  std::filesystem::rename(tmp, file);
}
}  // namespace

void make_self_signed(const std::filesystem::path& cert_file, const std::filesystem::path& key_file) {
  Key key(EVP_EC_gen("P-256"));
  check(key != nullptr, "EVP_EC_gen");
  Cert x(X509_new());
  check(x != nullptr, "X509_new");
  X509_set_version(x.get(), 2);
  unsigned char serial[16];
  check(RAND_bytes(serial, sizeof serial) == 1, "RAND_bytes");
  serial[0] &= 0x7F;
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(x.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(x.get()), -3600);
  X509_gmtime_adj(X509_getm_notAfter(x.get()), 365L * 24 * 3600);
  X509_set_pubkey(x.get(), key.get());
  X509_NAME* name = X509_get_subject_name(x.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("armtrack portal demo"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("127.0.0.1"),
                             -1, -1, 0);
  X509_set_issuer_name(x.get(), name);
  add_san(x.get(), "IP:127.0.0.1,IP:::1,DNS:localhost");
  check(X509_sign(x.get(), key.get(), EVP_sha256()) > 0, "X509_sign");
  std::error_code ec;
  std::filesystem::create_directories(cert_file.parent_path(), ec);
  write_pem(key_file, 0600, [&](FILE* f) {
    return PEM_write_PrivateKey(f, key.get(), nullptr, nullptr, 0, nullptr, nullptr);
  });
  write_pem(cert_file, 0644, [&](FILE* f) { return PEM_write_X509(f, x.get()); });
}

std::string certificate_fingerprint(const std::filesystem::path& cert_file) {
  FILE* f = std::fopen(cert_file.c_str(), "rb");
  if (!f) return "";
  Cert x(PEM_read_X509(f, nullptr, nullptr, nullptr));
  std::fclose(f);
  if (!x) return "";
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  X509_digest(x.get(), EVP_sha256(), md, &n);
  std::string out;
  char b[4];
  for (unsigned i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02X", md[i]);
    if (i) out += ':';
    out += b;
  }
  return out;
}

bool is_loopback(const std::string& a) {
  return a == "localhost" || a == "::1" || a == "[::1]" || a.rfind("127.", 0) == 0;
}

}  // namespace armtrack::portal
