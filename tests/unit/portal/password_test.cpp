#include <gtest/gtest.h>
#include <armtrack/portal/password.hpp>

namespace armtrack::portal {
namespace {

TEST(Password, needs_twelve_characters_not_bytes) {
  EXPECT_NE(check_password("short pass1", "ann"), "");    // 11
  EXPECT_EQ(check_password("correct horse", "ann"), "");  // 13, no composition rule
  EXPECT_NE(check_password("\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9", "ann"),
            "");  // 6 chars, 12 bytes
  EXPECT_EQ(
      check_password(
          "\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9",
          "ann"),
      "");
  EXPECT_NE(check_password(std::string(129, 'x'), "ann"), "");
}

TEST(Password, refuses_the_ten_thousand_most_common) {
  EXPECT_GE(common_password_count(), 10000u);
  EXPECT_TRUE(is_common_password("password"));
  EXPECT_TRUE(is_common_password("QWERTY"));
  EXPECT_TRUE(is_common_password("trustno1"));
  EXPECT_FALSE(is_common_password("violet tram ladder"));
  // One of the list's few entries of 12 characters or more: refused even though long enough.
  EXPECT_NE(check_password("unbelievable", "ann"), "");
  EXPECT_NE(check_password("Unbelievable", "ann"), "");
}

TEST(Password, refuses_the_account_name) { EXPECT_NE(check_password("AnnaSmith1234", "annasmith1234"), ""); }

TEST(Password, hashes_argon2id_with_owasp_parameters) {
  const auto phc = hash_password("violet tram ladder");
  EXPECT_EQ(phc.rfind("$argon2id$v=19$m=19456,t=2,p=1$", 0), 0u) << phc;
  EXPECT_TRUE(verify_password(phc, "violet tram ladder"));
  EXPECT_FALSE(verify_password(phc, "violet tram ladde"));
  EXPECT_FALSE(needs_rehash(phc));
  EXPECT_NE(hash_password("violet tram ladder"), phc);  // a fresh salt each time
}

TEST(Password, refuses_malformed_and_other_algorithms) {
  EXPECT_FALSE(verify_password("", "x"));
  EXPECT_FALSE(verify_password("$argon2i$v=19$m=4096,t=3,p=1$c2FsdHNhbHQ$aGFzaGhhc2g", "x"));
  EXPECT_FALSE(verify_password("$argon2id$garbage", "x"));
  HashParams weak;
  weak.m_cost_kib = 1024;
  weak.t_cost = 1;
  EXPECT_TRUE(needs_rehash(hash_password("violet tram ladder", weak)));
}

}  // namespace
}  // namespace armtrack::portal
