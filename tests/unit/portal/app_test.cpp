// The request handling as a browser sees it, without sockets: sign-in, cookies, CSRF and Origin,
// timeouts, throttling, the audit log, 404s that tell nothing, downloads with ranges.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "app_fixture.hpp"

namespace armtrack::portal::testing {
namespace {

using namespace std::chrono_literals;

std::string set_cookie(const Response& r, const std::string& name) {
  for (const auto& [k, v] : r.headers)
    if (k == "Set-Cookie" && v.rfind(name + "=", 0) == 0) return v;
  return "";
}

TEST(App, sign_in_sets_a_host_only_secure_strict_cookie_with_a_new_token) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.get("/login");
  c.cookies["__Host-armtrack"] = "attacker-chosen-token-0000000000";  // session fixation attempt
  const auto r = c.post("/login", "name=ann&password=violet+tram+ladder&next=/patients");
  ASSERT_EQ(r.status, 303);
  EXPECT_EQ(*r.header("Location"), "/patients");
  const auto cookie = set_cookie(r, "__Host-armtrack");
  EXPECT_NE(cookie.find("; Path=/; Secure; HttpOnly; SameSite=Strict"), std::string::npos) << cookie;
  EXPECT_EQ(cookie.find("Domain"), std::string::npos);
  EXPECT_EQ(cookie.find("attacker-chosen"), std::string::npos);
  EXPECT_EQ(c.get("/patients").status, 200);
}

TEST(App, wrong_password_and_unknown_name_answer_alike) {
  AppFixture f;
  f.add_account("ann");
  Client a{f.app()}, b{f.app()};
  const auto wrong = a.login("ann", "not+the+password");
  const auto unknown = b.login("nobody", "not+the+password");
  EXPECT_EQ(wrong.status, 401);
  EXPECT_EQ(unknown.status, 401);
  EXPECT_NE(wrong.body.find("do not match"), std::string::npos);
  EXPECT_NE(unknown.body.find("do not match"), std::string::npos);
}

TEST(App, pages_need_a_sign_in_and_say_so_with_401) {
  AppFixture f;
  Client c{f.app()};
  const auto r = c.get("/patients");
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(r.body.find("Please sign in"), std::string::npos);
  EXPECT_NE(r.body.find("value=\"/patients\""), std::string::npos);  // back here after signing in
}

TEST(App, every_response_carries_the_security_headers) {
  AppFixture f;
  Client c{f.app()};
  for (const char* path : {"/login", "/patients", "/nope", "/assets/../x"}) {
    const auto r = c.get(path);
    ASSERT_TRUE(r.header("Strict-Transport-Security")) << path;
    EXPECT_NE(r.header("Content-Security-Policy")->find("script-src 'self'"), std::string::npos);
    EXPECT_EQ(r.header("Content-Security-Policy")->find("unsafe-inline"), std::string::npos);
    EXPECT_EQ(*r.header("X-Content-Type-Options"), "nosniff");
    EXPECT_EQ(*r.header("X-Frame-Options"), "DENY");
  }
}

TEST(App, pages_have_no_inline_script) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann");
  for (const char* path : {"/patients", "/patients/P1", "/live", "/patients/P1/live", "/account"}) {
    const auto body = c.get(path).body;
    std::size_t at = 0;
    while ((at = body.find("<script", at)) != std::string::npos) {
      const auto end = body.find('>', at);
      const auto tag = body.substr(at, end - at);
      EXPECT_TRUE(tag.find("src=\"/assets/js/") != std::string::npos ||
                  tag.find("application/json") != std::string::npos)
          << path << ": " << tag;
      at = end;
    }
  }
}

TEST(App, state_changes_need_the_csrf_token_and_the_origin) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann");
  EXPECT_EQ(c.send("POST", "/patients/P1/notes", "text=hello").status, 403);  // no token
  EXPECT_EQ(c.send("POST", "/patients/P1/notes", "text=hello&csrf=wrong").status, 403);
  c.get("/patients/P1");
  EXPECT_EQ(
      c.send("POST", "/patients/P1/notes", "text=hello&csrf=" + c.csrf, {{"origin", "https://evil.example"}})
          .status,
      403);
  EXPECT_EQ(c.send("POST", "/patients/P1/notes", "text=hello&csrf=" + c.csrf, {{"origin", "null"}}).status,
            403);
  EXPECT_EQ(
      c.send("POST", "/patients/P1/notes", "text=hello&csrf=" + c.csrf, {{"sec-fetch-site", "cross-site"}})
          .status,
      403);
  EXPECT_TRUE(f.index().notes("P1").empty());
  EXPECT_EQ(c.post("/patients/P1/notes", "text=hello").status, 303);
  ASSERT_EQ(f.index().notes("P1").size(), 1u);
  EXPECT_EQ(f.index().notes("P1")[0].author, "ann");
}

TEST(App, the_sign_in_form_needs_its_own_token) {
  AppFixture f;
  f.add_account("ann");
  Client c{f.app()};
  EXPECT_EQ(c.send("POST", "/login", "name=ann&password=violet+tram+ladder&csrf=forged").status, 403);
  EXPECT_EQ(c.login("ann").status, 303);
}

TEST(App, logout_ends_the_session_on_the_server) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann");
  c.get("/patients");
  const auto stolen = c.cookies;  // a copy of the cookie, kept by someone else
  EXPECT_EQ(c.post("/logout", "").status, 303);
  Client thief(f.app(), stolen);
  EXPECT_EQ(thief.get("/patients").status, 401);
}

TEST(App, a_password_change_ends_every_session_of_the_account) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client one{f.app()}, two{f.app()};
  one.login("ann");
  two.login("ann");
  one.get("/account");
  EXPECT_EQ(
      one.post("/account/password", "current=violet+tram+ladder&new=unbelievable&repeat=unbelievable").status,
      400);
  EXPECT_EQ(one.post("/account/password",
                     "current=violet+tram+ladder&new=blue+kettle+morning&repeat=blue+kettle+morning")
                .status,
            303);
  EXPECT_EQ(one.get("/patients").status, 401);
  EXPECT_EQ(two.get("/patients").status, 401);
  Client three{f.app()};
  EXPECT_EQ(three.login("ann", "blue+kettle+morning").status, 303);
}

TEST(App, sessions_end_after_30_minutes_idle_and_12_hours_in_all) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann");
  f.advance(29min);
  EXPECT_EQ(c.get("/patients").status, 200);
  f.advance(31min);
  EXPECT_EQ(c.get("/patients").status, 401);
  Client busy{f.app()};
  busy.login("ann");
  for (int i = 0; i < 12 * 3; ++i) {
    f.advance(20min);
    ASSERT_EQ(busy.get("/patients").status, i < 35 ? 200 : 401) << i;
  }
  f.advance(20min);
  EXPECT_EQ(busy.get("/patients").status, 401);
}

TEST(App, five_failures_then_a_wait_then_a_lock_at_ten) {
  AppFixture f;
  f.add_account("ann");
  Client c{f.app()};
  for (int i = 0; i < 5; ++i) ASSERT_EQ(c.login("ann", "wrong").status, 401) << i;
  const auto wait = c.login("ann");  // the right password, but it is not even looked at yet
  ASSERT_EQ(wait.status, 429);
  EXPECT_NE(wait.body.find("wait"), std::string::npos);
  int evaluated = 5;
  for (int i = 0; i < 20 && evaluated < 10; ++i) {
    const auto r = c.login("ann", "wrong");
    if (r.status == 429) {
      f.advance(std::chrono::seconds(std::stoi(*r.header("Retry-After"))));
    } else {
      ASSERT_EQ(r.status, 401);
      ++evaluated;
    }
  }
  EXPECT_EQ(evaluated, 10);
  const auto locked = c.login("ann");
  EXPECT_EQ(locked.status, 429);
  EXPECT_NE(locked.body.find("locked for 15 minutes"), std::string::npos) << locked.body;
  f.advance(15min);
  EXPECT_EQ(c.login("ann").status, 303);
}

TEST(App, another_patients_url_answers_exactly_like_a_missing_one) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann");
  const auto sessions = f.index().sessions("P2");
  ASSERT_FALSE(sessions.empty());
  const auto other = c.get("/patients/P2");
  const auto missing = c.get("/patients/NOBODY");
  const auto other_session = c.get("/patients/P2/sessions/" + sessions[0].session_id);
  const auto cross = c.get("/patients/P1/sessions/" + sessions[0].session_id);  // P2's session under P1
  for (const auto* r : {&other, &missing, &other_session, &cross}) {
    EXPECT_EQ(r->status, 404);
    EXPECT_EQ(r->body, missing.body);
  }
  EXPECT_EQ(c.get("/patients").body.find(">P2<"),
            std::string::npos);  // not in the list (a token may hold "P2")
}

TEST(App, admins_see_no_patient_data_unless_assigned) {
  AppFixture f;
  f.add_account("root", Role::kAdmin);
  Client c{f.app()};
  c.login("root");
  EXPECT_EQ(c.get("/patients/P1").status, 404);
  EXPECT_EQ(c.get("/admin/accounts").status, 200);
  f.add_account("ann");
  Client ann{f.app()};
  ann.login("ann");
  EXPECT_EQ(ann.get("/admin/accounts").status, 403);
  c.get("/admin/accounts");
  EXPECT_EQ(c.post("/admin/accounts", "action=assign&account=root&patient=P1").status, 303);
  EXPECT_EQ(c.get("/patients/P1").status, 200);
}

TEST(App, the_audit_log_records_and_keeps_no_secret) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann", "wrong+guess+here");
  c.login("ann");
  c.get("/patients/P1");
  c.get("/patients/P2");
  const auto rows = f.index().audit_rows();
  auto find = [&](const std::string& action, const std::string& result_prefix,
                  const std::string& patient = "") {
    for (const auto& r : rows)
      if (r.event.action == action && r.event.result.rfind(result_prefix, 0) == 0 &&
          r.event.patient == patient)
        return &r;
    return static_cast<const AuditRow*>(nullptr);
  };
  ASSERT_TRUE(find("login", "failed"));
  ASSERT_TRUE(find("login", "ok"));
  ASSERT_TRUE(find("view", "ok", "P1"));
  ASSERT_TRUE(find("view", "denied", "P2"));
  EXPECT_EQ(find("login", "ok")->event.address, "10.0.0.7");
  EXPECT_EQ(find("login", "ok")->t_utc.back(), 'Z');
  for (const auto& r : rows) {
    const auto all = r.event.user + r.event.patient + r.event.session + r.event.action + r.event.result;
    EXPECT_EQ(all.find("violet"), std::string::npos);
    EXPECT_EQ(all.find("wrong"), std::string::npos);
    EXPECT_EQ(all.find(c.cookies["__Host-armtrack"]), std::string::npos);
  }
  EXPECT_TRUE(verify_audit(f.index()).ok);
}

void sql(const std::filesystem::path& db, const std::string& text) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(h, text.c_str(), nullptr, nullptr, &err);
  const std::string why = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(h);
  if (rc != SQLITE_OK) throw std::runtime_error(why);
}

class AuditTamper : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 0; i < 6; ++i) f.app().audit("ann", "P1", "S" + std::to_string(i), "view", "ok", "10.0.0.1");
    ASSERT_TRUE(verify_audit(f.index()).ok);
    db = f.dir() / "index.db";
  }
  AppFixture f;
  std::filesystem::path db;
};

TEST_F(AuditTamper, the_database_refuses_changes_and_deletions) {
  EXPECT_THROW(sql(db, "UPDATE audit SET result = 'denied' WHERE id = 3"), std::runtime_error);
  EXPECT_THROW(sql(db, "DELETE FROM audit WHERE id = 3"), std::runtime_error);
  EXPECT_TRUE(verify_audit(f.index()).ok);
}

TEST_F(AuditTamper, verify_names_a_changed_row) {
  sql(db, "DROP TRIGGER audit_no_update; UPDATE audit SET user_name = 'bob' WHERE id = 3");
  const auto c = verify_audit(f.index());
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.first_bad_id, 3);
  EXPECT_NE(c.why.find("row 3 was changed"), std::string::npos) << c.why;
}

TEST_F(AuditTamper, verify_names_a_changed_row_whose_hash_was_recomputed) {
  const auto rows = f.index().audit_rows();
  AuditEvent e = rows[2].event;
  e.user = "bob";
  const auto forged = audit_hash(rows[2].prev_hash, 3, rows[2].t_utc, e);
  sql(db, "DROP TRIGGER audit_no_update; UPDATE audit SET user_name = 'bob', hash = '" + forged +
              "' WHERE id = 3");
  const auto c = verify_audit(f.index());
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.first_bad_id, 3);
  EXPECT_NE(c.why.find("recomputed"), std::string::npos) << c.why;
}

TEST_F(AuditTamper, verify_names_removed_rows) {
  sql(db, "DROP TRIGGER audit_no_delete; DELETE FROM audit WHERE id = 4");
  const auto c = verify_audit(f.index());
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.first_bad_id, 4);
  EXPECT_NE(c.why.find("removed"), std::string::npos) << c.why;
}

TEST(App, downloads_answer_range_requests) {
  AppFixture f;
  f.add_account("ann", Role::kClinician, {"P1"});
  Client c{f.app()};
  c.login("ann");
  const auto s = f.index().sessions("P1").at(0);
  const auto base = "/patients/P1/sessions/" + s.session_id + "/export/csv";
  const auto whole = c.get(base);
  ASSERT_EQ(whole.status, 200);
  EXPECT_EQ(*whole.header("Accept-Ranges"), "bytes");
  ASSERT_FALSE(whole.file.empty());
  const auto part = c.send("GET", base, "", {{"range", "bytes=10-19"}});
  EXPECT_EQ(part.status, 206);
  EXPECT_EQ(part.file_offset, 10u);
  EXPECT_EQ(part.file_length, 10u);
  EXPECT_EQ(*part.header("Content-Range"), "bytes 10-19/" + std::to_string(whole.file_length));
  const auto stale = c.send("GET", base, "", {{"range", "bytes=10-19"}, {"if-range", "\"other\""}});
  EXPECT_EQ(stale.status, 200);
  EXPECT_EQ(c.send("GET", base, "", {{"range", "bytes=99999999-"}}).status, 416);
  EXPECT_EQ(c.get("/patients/P1/sessions/" + s.session_id + "/export/exe").status, 404);
}

}  // namespace
}  // namespace armtrack::portal::testing
