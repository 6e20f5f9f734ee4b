#pragma once
// The few cryptographic helpers the portal needs, over OpenSSL: random tokens, SHA-256, constant-time
// comparison.
#include <cstddef>
#include <string>
#include <string_view>

namespace armtrack::portal {

/// `bytes` random bytes from OpenSSL's CSPRNG, base64url without padding. Throws std::runtime_error
/// when the generator fails (never returns a weak token).
std::string random_token(std::size_t bytes = 32);
/// Raw random bytes (salts).
std::string random_bytes(std::size_t bytes);
/// SHA-256 of `data`, lower-case hex (64 characters).
std::string sha256_hex(std::string_view data);
/// Equal contents, in time that depends only on the lengths.
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace armtrack::portal
