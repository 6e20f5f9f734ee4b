#include <argon2.h>
#include <armtrack/portal/crypto.hpp>
#include <armtrack/portal/password.hpp>

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace armtrack::portal {

namespace detail {
extern const char* const kCommonPasswords[];
extern const std::size_t kCommonPasswordCount;
}  // namespace detail

namespace {

std::size_t code_points(std::string_view s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string ascii_lower(std::string_view s) {
  std::string o(s);
  for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

const std::unordered_set<std::string_view>& common_set() {
  static const std::unordered_set<std::string_view> set(
      detail::kCommonPasswords, detail::kCommonPasswords + detail::kCommonPasswordCount);
  return set;
}

}  // namespace

bool is_common_password(std::string_view password) { return common_set().count(ascii_lower(password)) > 0; }

std::size_t common_password_count() { return common_set().size(); }

std::string check_password(std::string_view password, std::string_view account,
                           const PasswordPolicy& policy) {
  const auto n = code_points(password);
  if (n < policy.min_length)
    return "the password has " + std::to_string(n) + " characters; at least " +
           std::to_string(policy.min_length) + " are needed (a few words make a good one)";
  if (n > policy.max_length)
    return "the password has " + std::to_string(n) + " characters; at most " +
           std::to_string(policy.max_length) + " are accepted";
  if (is_common_password(password))
    return "this password is one of the 10,000 most common passwords; choose another";
  if (!account.empty() && ascii_lower(password) == ascii_lower(account))
    return "the password must not be the account name";
  return "";
}

std::string hash_password(std::string_view password, const HashParams& p) {
  const auto salt = random_bytes(p.salt_bytes);
  const std::size_t len =
      argon2_encodedlen(p.t_cost, p.m_cost_kib, p.parallelism, static_cast<std::uint32_t>(p.salt_bytes),
                        static_cast<std::uint32_t>(p.hash_bytes), Argon2_id);
  std::string encoded(len, '\0');
  const int rc =
      argon2id_hash_encoded(p.t_cost, p.m_cost_kib, p.parallelism, password.data(), password.size(),
                            salt.data(), salt.size(), p.hash_bytes, encoded.data(), len);
  if (rc != ARGON2_OK)
    throw std::runtime_error(std::string("Argon2id hashing failed: ") + argon2_error_message(rc));
  encoded.resize(encoded.find('\0'));
  return encoded;
}

bool verify_password(std::string_view phc, std::string_view password) {
  if (phc.rfind("$argon2id$", 0) != 0) return false;
  const std::string encoded(phc);  // argon2 wants a NUL-terminated string
  return argon2id_verify(encoded.c_str(), password.data(), password.size()) == ARGON2_OK;
}

bool needs_rehash(std::string_view phc, const HashParams& p) {
  const std::string want = "$argon2id$v=19$m=" + std::to_string(p.m_cost_kib) +
                           ",t=" + std::to_string(p.t_cost) + ",p=" + std::to_string(p.parallelism) + "$";
  return phc.rfind(want, 0) != 0;
}

}  // namespace armtrack::portal
