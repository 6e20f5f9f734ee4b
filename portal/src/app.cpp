// The gate every request passes: parse, route, sign-in, CSRF and Origin, authorization, handler,
// security headers. Handlers live in the *_pages.cpp files.
#include <armtrack/dds/clock.hpp>
#include <armtrack/portal/crypto.hpp>

#include <cstdio>

#include "handlers.hpp"

namespace armtrack::portal {
using namespace detail;

namespace {

// Matches a route pattern against the path's segments, filling {name} parameters.
bool match(const char* pattern, const std::vector<std::string>& segs,
           std::map<std::string, std::string>& out) {
  const auto pat = split_path(pattern).value_or(std::vector<std::string>{});
  out.clear();
  for (std::size_t i = 0; i < pat.size(); ++i) {
    if (pat[i] == "{*}") {
      std::string rest;
      for (std::size_t j = i; j < segs.size(); ++j) rest += (j > i ? "/" : "") + segs[j];
      out["*"] = rest;
      return i < segs.size();
    }
    if (i >= segs.size()) return false;
    if (pat[i].size() > 2 && pat[i].front() == '{')
      out[pat[i].substr(1, pat[i].size() - 2)] = segs[i];
    else if (pat[i] != segs[i])
      return false;
  }
  return pat.size() == segs.size();
}

const char* action_of(const Route& r) {
  const std::string p = r.pattern;
  if (p.find("/live") != std::string::npos) return "live";
  if (p.find("/replay") != std::string::npos) return "replay";
  if (p.find("/export") != std::string::npos || p.find("report.html") != std::string::npos) return "export";
  if (std::string(r.method) == "POST") return "change";
  return "view";
}

void security_headers(Response& r) {
  r.set("Strict-Transport-Security", "max-age=31536000; includeSubDomains");
  if (!r.header("Content-Security-Policy"))
    r.set("Content-Security-Policy",
          "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
          "connect-src 'self'; font-src 'self'; form-action 'self'; frame-ancestors 'none'; base-uri 'none'");
  r.set("X-Content-Type-Options", "nosniff");
  r.set("X-Frame-Options", "DENY");
  // same-origin, not no-referrer: with no-referrer browsers send "Origin: null" on form posts, and
  // the Origin check needs the real one. Other sites still get no Referer.
  r.set("Referrer-Policy", "same-origin");
  r.set("Cross-Origin-Opener-Policy", "same-origin");
  r.set("Cross-Origin-Resource-Policy", "same-origin");
  r.set("Permissions-Policy", "camera=(), microphone=(), geolocation=(), payment=()");
  if (!r.header("Cache-Control")) r.set("Cache-Control", "no-store");
}

// Origin (and Fetch Metadata) of a state-changing request: it must come from the portal's own pages.
std::string origin_problem(const Ctx& c) {
  if (const auto* site = c.req.header("sec-fetch-site"); site && *site == "cross-site")
    return "the request came from another site";
  const auto* origin = c.req.header("origin");
  if (!origin) return "the request has no Origin header";
  const auto got = parse_origin(*origin);
  std::string want = c.app.options().public_origin;
  if (want.empty()) {
    const auto* host = c.req.header("host");
    if (!host) return "the request has no Host header";
    want = "https://" + *host;
  }
  for (auto& ch : want) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (!got || *got != want) return "the request came from " + *origin + ", not from " + want;
  return "";
}

// The CSRF token of a state-changing request: the session's for a signed-in user; for the sign-in
// form (no session yet) the token of its own cookie (double submit).
bool csrf_ok(const Ctx& c) {
  const auto* sent = c.form.get("csrf");
  const std::string* header = c.req.header("x-csrf-token");
  const std::string token = sent ? *sent : header ? *header : "";
  if (token.empty()) return false;
  if (c.who) return constant_time_equal(token, c.who->session.csrf);
  const auto cookies = parse_cookies(c.req.header("cookie") ? *c.req.header("cookie") : "");
  const auto* login = cookies.get(kLoginCookie);
  return login && constant_time_equal(token, *login);
}

Response refuse(Ctx& c, Decision d, const char* action) {
  switch (d) {
    case Decision::kUnauthenticated:
      c.audit(action, "denied: not signed in");
      return login_required(c);
    case Decision::kForbidden:
      c.audit(action, "denied: not an admin");
      return html_response(403, "<p>This page is for admins.</p>");
    default:
      c.audit(action, "denied: not found or not assigned");
      return not_found();
  }
}

}  // namespace

App::App(Index& index, StoreAccess& store, LiveHub* live, AppOptions options)
    : index_(index), store_(store), live_(live), options_(std::move(options)) {
  if (!options_.clock) options_.clock = [] { return dds::now_ns(); };
}

App::~App() = default;

Response App::handle(const Request& req) {
  Response r;
  try {
    const auto target = split_target(req.target);
    const auto segs = target ? split_path(target->first) : std::nullopt;
    if (!segs) {
      r = text_response(400, "The address is not valid.");
    } else {
      const std::string method = req.method == "HEAD" ? "GET" : req.method;
      const Route* route = nullptr;
      bool path_known = false;
      std::map<std::string, std::string> params;
      for (const auto& candidate : routes()) {
        if (!match(candidate.pattern, *segs, params)) continue;
        path_known = true;
        if (method == candidate.method) {
          route = &candidate;
          break;
        }
      }
      if (!route) {
        r = path_known ? text_response(405, "This address does not take " + req.method + " requests.")
                       : not_found();
      } else {
        if (!match(route->pattern, *segs, params)) params.clear();
        Ctx c{*this, req,   std::string(target->first), parse_form(target->second), {}, resolve(req),
              {},    params};
        if (params.count("code")) c.target.patient = params["code"];
        if (params.count("session")) c.target.session = params["session"];
        r = run(c, *route);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack portal: %s %s failed: %s\n", req.method.c_str(),
                 req.target.substr(0, req.target.find('?')).c_str(), e.what());
    r = text_response(500, "Something went wrong on the portal; the error was logged.");
  }
  security_headers(r);
  return r;
}

Response App::run(Ctx& c, const Route& route) {
  const char* action = action_of(route);
  if (std::string(route.method) == "POST") {
    const auto* ct = c.req.header("content-type");
    if (!ct || media_type(*ct) != "application/x-www-form-urlencoded")
      return text_response(415, "Expected a form (application/x-www-form-urlencoded).");
    c.form = parse_form(c.req.body);
    if (const auto why = origin_problem(c); !why.empty()) {
      c.audit(action, "denied: " + why);
      return text_response(403, "Refused: " + why + ". Use the portal's own pages.");
    }
    if (!csrf_ok(c)) {
      c.audit(action, "denied: missing or wrong CSRF token");
      return html_response(403, "<p>This form has expired. Go back, reload the page and try again.</p>");
    }
  }
  const auto d = authorize(c.who ? &*c.who : nullptr, route.access, c.target, index_);
  if (d != Decision::kAllow) return refuse(c, d, action);
  return route.handler(c);
}

}  // namespace armtrack::portal
