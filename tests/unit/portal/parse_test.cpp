#include <gtest/gtest.h>
#include <armtrack/portal/parse.hpp>

namespace armtrack::portal {
namespace {

TEST(Parse, decodes_percent_and_plus) {
  EXPECT_EQ(percent_decode("a%20b+c", true), "a b c");
  EXPECT_EQ(percent_decode("a%20b+c", false), "a b+c");
  EXPECT_EQ(percent_decode("%C3%A9", false), "\xC3\xA9");
}

TEST(Parse, refuses_bad_escapes_and_nul) {
  EXPECT_FALSE(percent_decode("%", false));
  EXPECT_FALSE(percent_decode("%4", false));
  EXPECT_FALSE(percent_decode("%zz", false));
  EXPECT_FALSE(percent_decode("a%00b", false));
}

TEST(Parse, splits_targets_and_paths) {
  const auto t = split_target("/patients/P1?x=1#frag");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->first, "/patients/P1");
  EXPECT_EQ(t->second, "x=1");
  EXPECT_FALSE(split_target("http://evil/"));
  EXPECT_FALSE(split_target(""));
  EXPECT_EQ(*split_path("//patients//P%201/"), (std::vector<std::string>{"patients", "P 1"}));
}

TEST(Parse, refuses_dot_segments_and_encoded_slashes) {
  EXPECT_FALSE(split_path("/assets/../index.db"));
  EXPECT_FALSE(split_path("/assets/%2e%2e/x"));
  EXPECT_FALSE(split_path("/assets/a%2Fb"));
  EXPECT_FALSE(split_path("/a/%00"));
}

TEST(Parse, reads_forms_in_order_and_skips_bad_pairs) {
  const auto f = parse_form("name=ann&password=a%26b%3Dc&=x&bad=%zz&flag&name=bob");
  EXPECT_EQ(*f.get("name"), "ann");
  EXPECT_EQ(*f.get("password"), "a&b=c");
  EXPECT_EQ(*f.get("flag"), "");
  EXPECT_EQ(f.get("bad"), nullptr);
  EXPECT_EQ(f.items.size(), 4u);
}

TEST(Parse, stops_lists_at_the_item_limit) {
  std::string many;
  for (int i = 0; i < 1000; ++i) many += std::string("a") + std::to_string(i) + "=1&";
  EXPECT_EQ(parse_form(many).items.size(), kMaxItems);
}

TEST(Parse, reads_cookies) {
  const auto c = parse_cookies("a=1; __Host-armtrack=tok_en-1 ;  q=\"quoted\"; junk; =x");
  EXPECT_EQ(*c.get("a"), "1");
  EXPECT_EQ(*c.get("__Host-armtrack"), "tok_en-1");
  EXPECT_EQ(*c.get("q"), "quoted");
  EXPECT_EQ(c.items.size(), 3u);
}

TEST(Parse, resolves_ranges) {
  auto r = parse_range("bytes=0-99", 1000);
  EXPECT_EQ(r.status, RangeStatus::kSatisfiable);
  EXPECT_EQ(r.range.first, 0u);
  EXPECT_EQ(r.range.last, 99u);
  r = parse_range("bytes=900-", 1000);
  EXPECT_EQ(r.range.first, 900u);
  EXPECT_EQ(r.range.last, 999u);
  r = parse_range("bytes=-100", 1000);
  EXPECT_EQ(r.range.first, 900u);
  r = parse_range("bytes=-5000", 1000);
  EXPECT_EQ(r.range.first, 0u);
  r = parse_range("bytes=990-5000", 1000);
  EXPECT_EQ(r.range.last, 999u);
  EXPECT_EQ(parse_range("bytes=1000-", 1000).status, RangeStatus::kUnsatisfiable);
  EXPECT_EQ(parse_range("bytes=-0", 1000).status, RangeStatus::kUnsatisfiable);
}

TEST(Parse, ignores_ranges_it_cannot_serve_alone) {
  EXPECT_EQ(parse_range("bytes=0-1,5-6", 1000).status, RangeStatus::kNone);
  EXPECT_EQ(parse_range("items=0-1", 1000).status, RangeStatus::kNone);
  EXPECT_EQ(parse_range("bytes=9-3", 1000).status, RangeStatus::kNone);
  EXPECT_EQ(parse_range("bytes=a-b", 1000).status, RangeStatus::kNone);
  EXPECT_EQ(parse_range("bytes=99999999999999999999-", 1000).status, RangeStatus::kNone);
}

TEST(Parse, reads_origins) {
  EXPECT_EQ(parse_origin("https://127.0.0.1:8443"), "https://127.0.0.1:8443");
  EXPECT_EQ(parse_origin("HTTPS://Portal.Example:443"), "https://portal.example:443");
  EXPECT_FALSE(parse_origin("null"));
  EXPECT_FALSE(parse_origin("https://a b"));
  EXPECT_FALSE(parse_origin("ftp://x"));
}

TEST(Parse, media_types_and_header_values) {
  EXPECT_EQ(media_type("Application/X-WWW-Form-Urlencoded; charset=UTF-8"),
            "application/x-www-form-urlencoded");
  EXPECT_TRUE(safe_header_value("attachment; filename=\"a.csv\""));
  EXPECT_FALSE(safe_header_value("a\r\nSet-Cookie: x"));
}

}  // namespace
}  // namespace armtrack::portal
