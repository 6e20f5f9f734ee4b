#include "html.hpp"

#include <armtrack/store/report.hpp>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace armtrack::portal::detail {

std::string esc(std::string_view text) { return store::html_escape(text); }

std::string num(const char* format, double v) {
  if (!std::isfinite(v)) return "\xE2\x80\x93";
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

namespace {
std::string strf(std::int64_t t_ns, const char* f) {
  const std::time_t s = static_cast<std::time_t>(t_ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char b[64];
  std::strftime(b, sizeof b, f, &tm);
  return b;
}
}  // namespace

std::string when(std::int64_t t_ns) { return strf(t_ns, "%Y-%m-%d %H:%M UTC"); }
std::string day(std::int64_t t_ns) { return strf(t_ns, "%Y-%m-%d"); }

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "\xE2\x80\x93";
  if (s < 60) return num("%.0f s", s);
  if (s < 3600) return num("%.0f min ", std::floor(s / 60)) + num("%.0f s", std::fmod(s, 60));
  return num("%.0f h ", std::floor(s / 3600)) + num("%.0f min", std::fmod(s, 3600) / 60);
}

std::string url_part(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string o;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      o += static_cast<char>(c);
    } else {
      o += '%';
      o += kHex[c >> 4];
      o += kHex[c & 15];
    }
  }
  return o;
}

std::string data_block(const std::string& id, const std::string& json) {
  std::string safe;
  safe.reserve(json.size());
  for (char c : json) {
    if (c == '<')
      safe += "\\u003c";
    else
      safe += c;
  }
  return "<script type=\"application/json\" id=\"" + esc(id) + "\">" + safe + "</script>\n";
}

std::string csrf_field(const Ctx& c) {
  return c.who ? "<input type=\"hidden\" name=\"csrf\" value=\"" + esc(c.who->session.csrf) + "\">" : "";
}

std::string layout(const Ctx& c, const Page& p) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      "<title>" +
      esc(p.title) +
      " \xE2\x80\x93 armtrack portal</title>"
      "<link rel=\"icon\" href=\"/assets/favicon.svg\" type=\"image/svg+xml\">"
      "<link rel=\"stylesheet\" href=\"/assets/css/portal.css\">"
      "<link rel=\"stylesheet\" href=\"/assets/vendor/uPlot.min.css\">"
      "</head><body>\n<a class=\"skip\" href=\"#main\">Skip to the content</a>\n"
      "<header class=\"top\"><a class=\"brand\" href=\"/patients\">armtrack <span>portal</span></a>\n";
  if (c.who) {
    auto item = [&](const char* key, const char* href, const char* label) {
      return std::string("<a href=\"") + href + "\"" + (p.nav == key ? " aria-current=\"page\"" : "") + ">" +
             label + "</a>";
    };
    h += "<nav aria-label=\"Main\">" + item("patients", "/patients", "Patients") +
         item("live", "/live", "Live now");
    if (c.who->account.role == Role::kAdmin) h += item("admin", "/admin/accounts", "Accounts");
    h += "</nav>\n<div class=\"me\"><a href=\"/account\"" +
         std::string(p.nav == "account" ? " aria-current=\"page\"" : "") + ">" + esc(c.who->account.name) +
         "</a> <span class=\"role\">" + to_string(c.who->account.role) +
         "</span><form method=\"post\" action=\"/logout\">" + csrf_field(c) +
         "<button type=\"submit\" class=\"link\">Sign out</button></form></div>\n";
  }
  h += "</header>\n<main id=\"main\">\n" + p.body +
       "</main>\n<footer>armtrack portal &middot; times in UTC"
       " &middot; every view of patient data is recorded in the audit log</footer>\n";
  for (const auto& s : p.scripts)
    h += "<script type=\"module\" src=\"/assets/js/" + esc(s) + "\"></script>\n";
  return h + "</body></html>\n";
}

}  // namespace armtrack::portal::detail
