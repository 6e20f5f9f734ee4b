#pragma once
// A self-signed certificate for the loopback demo (ECDSA P-256, 1 year, subjectAltName
// IP:127.0.0.1, IP:::1, DNS:localhost), made with OpenSSL at first start. A real deployment gives
// --cert/--key from the hospital's certificate authority.
#include <filesystem>
#include <string>

namespace armtrack::portal {

/// Writes `cert` and `key` (PEM; the key mode 0600). Throws std::runtime_error naming the file.
void make_self_signed(const std::filesystem::path& cert, const std::filesystem::path& key);

/// SHA-256 fingerprint of the certificate in `cert` ("AB:CD:..."), for the user to compare.
std::string certificate_fingerprint(const std::filesystem::path& cert);

/// True for a loopback address (127.0.0.0/8, ::1, "localhost").
bool is_loopback(const std::string& address);

}  // namespace armtrack::portal
