// Signing in and out, the account page (password change), and the common responses.
#include <armtrack/portal/crypto.hpp>

#include <thread>

#include "html.hpp"

namespace armtrack::portal::detail {

namespace {

constexpr const char* kCookieAttributes = "; Path=/; Secure; HttpOnly; SameSite=Strict";

std::string safe_next(const std::string* next) {
  if (!next || next->empty() || (*next)[0] != '/' || next->rfind("//", 0) == 0 ||
      next->find('\\') != std::string::npos || !safe_header_value(*next) || next->size() > 512)
    return "/patients";
  return *next;
}

Response login_form(Ctx& c, int status, const std::string& message, const std::string& next) {
  const std::string token = random_token(24);
  std::string b = "<section class=\"narrow\"><h1>Sign in</h1>\n";
  if (!message.empty()) b += "<p class=\"error\" role=\"alert\">" + esc(message) + "</p>\n";
  b +=
      "<form method=\"post\" action=\"/login\" class=\"stack\">"
      "<input type=\"hidden\" name=\"csrf\" value=\"" +
      token +
      "\">"
      "<input type=\"hidden\" name=\"next\" value=\"" +
      esc(next) +
      "\">"
      "<label for=\"name\">Account name</label>"
      "<input id=\"name\" name=\"name\" autocomplete=\"username\" required autofocus maxlength=\"64\">"
      "<label for=\"password\">Password</label>"
      "<input id=\"password\" name=\"password\" type=\"password\" autocomplete=\"current-password\" required>"
      "<button type=\"submit\">Sign in</button></form>\n"
      "<p class=\"note\">Accounts are made by an administrator (<code>armtrack portal user add</code>).</p>"
      "</section>\n";
  auto r = html_response(status, layout(c, {"Sign in", "", b, {}}));
  r.headers.emplace_back("Set-Cookie",
                         std::string(kLoginCookie) + "=" + token + kCookieAttributes + "; Max-Age=900");
  return r;
}

std::string seconds_text(std::int64_t ns) {
  const auto s = (ns + 999'999'999) / 1'000'000'000;
  return s >= 120 ? std::to_string((s + 59) / 60) + " minutes" : std::to_string(s) + " seconds";
}

// Same cost for a name without an account (or a disabled one) as for a real one, so that the time
// taken does not tell which names exist.
const std::string& dummy_hash() {
  static const std::string h = hash_password(random_token(16));
  return h;
}

// One lock per login name; the holder keeps its lock alive even if the map is cleared meanwhile.
std::shared_ptr<std::mutex> name_lock(const std::string& name) {
  static std::mutex guard;
  static std::map<std::string, std::shared_ptr<std::mutex>> locks;
  std::lock_guard lock(guard);
  if (locks.size() > 10000) locks.clear();
  auto& m = locks[name];
  if (!m) m = std::make_shared<std::mutex>();
  return m;
}

}  // namespace

Response html_response(int status, std::string body) {
  Response r;
  r.status = status;
  r.body = std::move(body);
  r.set("Content-Type", "text/html; charset=utf-8");
  return r;
}

Response json_response(int status, std::string body) {
  Response r;
  r.status = status;
  r.body = std::move(body);
  r.set("Content-Type", "application/json");
  return r;
}

Response text_response(int status, const std::string& text) {
  Response r;
  r.status = status;
  r.body = text + "\n";
  r.set("Content-Type", "text/plain; charset=utf-8");
  return r;
}

Response redirect(const std::string& location) {
  Response r;
  r.status = 303;
  r.set("Location", location);
  return r;
}

Response not_found() {
  return html_response(
      404,
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Not found \xE2\x80\x93 "
      "armtrack portal</title><link rel=\"stylesheet\" href=\"/assets/css/portal.css\"></head><body>"
      "<main id=\"main\"><h1>Not found</h1><p>There is nothing here, or nothing you have access "
      "to. <a href=\"/patients\">Your patients</a></p></main></body></html>\n");
}

Response home(Ctx& c) { return redirect(c.who ? "/patients" : "/login"); }

Response login_required(Ctx& c) {
  return login_form(c, 401, "Please sign in to see this page.",
                    c.req.method == "GET" ? c.req.target : "/patients");
}

Response login_page(Ctx& c) {
  if (c.who) return redirect("/patients");
  std::string msg;
  if (c.query.get("out")) msg = "You are signed out.";
  if (c.query.get("changed")) msg = "Your password was changed; please sign in with the new one.";
  return login_form(c, 200, msg, safe_next(c.query.get("next")));
}

Response login_submit(Ctx& c) {
  const std::string name = c.form.get("name") ? *c.form.get("name") : "";
  const std::string password = c.form.get("password") ? *c.form.get("password") : "";
  const std::string next = safe_next(c.form.get("next"));
  const std::string shown = valid_account_name(name) ? name : "(invalid name)";
  const auto name_mutex = name_lock(shown);
  std::lock_guard serial(*name_mutex);  // one evaluation at a time per name: the throttle holds
  const auto account = valid_account_name(name) ? c.app.index().account(name) : std::nullopt;
  auto state = c.app.throttle_of(account, shown);
  const auto now = c.app.now_ns();
  const auto gate = throttle_gate(state, now, c.app.options().throttle);
  if (gate.gate != Gate::kEvaluate) {
    const char* why = gate.gate == Gate::kLocked ? "locked"
                      : gate.gate == Gate::kWait ? "waiting after failures"
                                                 : "hourly limit";
    c.app.audit(shown, "", "", "login", std::string("refused: ") + why, c.address());
    const auto wait = seconds_text(gate.retry_after_ns - now);
    auto r = login_form(c, 429,
                        gate.gate == Gate::kLocked
                            ? "Too many failed attempts: this account is locked for " + wait + "."
                            : "Too many failed attempts: wait " + wait + " before trying again.",
                        next);
    r.set("Retry-After", std::to_string((gate.retry_after_ns - now + 999'999'999) / 1'000'000'000));
    return r;
  }
  const bool usable = account && !account->disabled;
  const bool ok = c.app.verify_limited(usable ? account->password_phc : dummy_hash(), password) && usable;
  throttle_record(state, ok, now, c.app.options().throttle);
  c.app.set_throttle(account, shown, state);
  if (!ok) {
    c.app.audit(shown, "", "", "login", account && account->disabled ? "failed: account disabled" : "failed",
                c.address());
    return login_form(c, 401, "The account name and password do not match.", next);
  }
  if (needs_rehash(account->password_phc))
    c.app.index().set_password(account->id, hash_password(password), now);
  const std::string token = random_token(32);
  c.app.index().add_web_session({sha256_hex(token), account->id, random_token(32), now, now, c.address()});
  const auto idle =
      std::chrono::duration_cast<std::chrono::nanoseconds>(c.app.options().idle_timeout).count();
  const auto abs =
      std::chrono::duration_cast<std::chrono::nanoseconds>(c.app.options().absolute_timeout).count();
  c.app.index().purge_web_sessions(now - idle, now - abs);
  c.app.audit(account->name, "", "", "login", "ok", c.address());
  auto r = redirect(next);
  r.headers.emplace_back("Set-Cookie", std::string(kSessionCookie) + "=" + token + kCookieAttributes);
  r.headers.emplace_back("Set-Cookie", std::string(kLoginCookie) + "=" + kCookieAttributes + "; Max-Age=0");
  return r;
}

Response logout(Ctx& c) {
  c.app.index().delete_web_session(c.who->session.token_hash);
  c.app.audit(c.user(), "", "", "logout", "ok", c.address());
  auto r = redirect("/login?out=1");
  r.headers.emplace_back("Set-Cookie", std::string(kSessionCookie) + "=" + kCookieAttributes + "; Max-Age=0");
  return r;
}

namespace {
Response account_form(Ctx& c, int status, const std::string& message) {
  const auto& a = c.who->account;
  std::string b = "<h1>Your account</h1>\n<p>Signed in as <b>" + esc(a.name) + "</b> (" + to_string(a.role) +
                  "), " + std::to_string(c.app.index().assigned(a.id).size()) +
                  " patient(s) assigned. Password last changed " + when(a.password_changed_ns) +
                  ".</p>\n"
                  "<section class=\"narrow\"><h2>Change your password</h2>\n";
  if (!message.empty()) b += "<p class=\"error\" role=\"alert\">" + esc(message) + "</p>\n";
  b += "<form method=\"post\" action=\"/account/password\" class=\"stack\">" + csrf_field(c) +
       "<label for=\"current\">Current password</label>"
       "<input id=\"current\" name=\"current\" type=\"password\" autocomplete=\"current-password\" required>"
       "<label for=\"new\">New password</label>"
       "<input id=\"new\" name=\"new\" type=\"password\" autocomplete=\"new-password\" required "
       "minlength=\"12\" "
       "aria-describedby=\"pw-hint\">"
       "<p id=\"pw-hint\" class=\"note\">At least 12 characters. Any characters; a few words make a good "
       "password. The 10,000 most common passwords are refused.</p>"
       "<label for=\"repeat\">New password again</label>"
       "<input id=\"repeat\" name=\"repeat\" type=\"password\" autocomplete=\"new-password\" required>"
       "<button type=\"submit\">Change password</button></form>\n<p class=\"note\">Changing it signs you out "
       "everywhere.</p></section>\n";
  return html_response(status, layout(c, {"Account", "account", b, {}}));
}
}  // namespace

Response account_page(Ctx& c) { return account_form(c, 200, ""); }

Response password_submit(Ctx& c) {
  const auto get = [&](const char* k) { return c.form.get(k) ? *c.form.get(k) : std::string(); };
  const auto& a = c.who->account;
  const auto name_mutex = name_lock(a.name);
  std::lock_guard serial(*name_mutex);
  const std::optional<Account> account = a;
  auto state = c.app.throttle_of(account, a.name);
  const auto now = c.app.now_ns();
  if (throttle_gate(state, now, c.app.options().throttle).gate != Gate::kEvaluate) {
    c.app.audit(a.name, "", "", "password change", "refused: throttled", c.address());
    return account_form(c, 429, "Too many wrong passwords: try again later.");
  }
  const bool ok = c.app.verify_limited(a.password_phc, get("current"));
  throttle_record(state, ok, now, c.app.options().throttle);
  c.app.set_throttle(account, a.name, state);
  if (!ok) {
    c.app.audit(a.name, "", "", "password change", "failed: wrong current password", c.address());
    return account_form(c, 400, "The current password is not right.");
  }
  if (get("new") != get("repeat")) return account_form(c, 400, "The two new passwords are not the same.");
  if (const auto why = check_password(get("new"), a.name); !why.empty())
    return account_form(c, 400, "Not changed: " + why + ".");
  c.app.index().set_password(a.id, hash_password(get("new")), now);
  c.app.index().delete_web_sessions_of(a.id);
  c.app.audit(a.name, "", "", "password change", "ok", c.address());
  auto r = redirect("/login?changed=1");
  r.headers.emplace_back("Set-Cookie", std::string(kSessionCookie) + "=" + kCookieAttributes + "; Max-Age=0");
  return r;
}

}  // namespace armtrack::portal::detail
