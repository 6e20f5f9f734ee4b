#pragma once
// Internal: what a route handler gets, the route table, and the handlers (one file per page group).
#include <armtrack/portal/app.hpp>
#include <armtrack/portal/authz.hpp>
#include <armtrack/portal/parse.hpp>

#include <map>
#include <optional>
#include <string>

namespace armtrack::portal::detail {

/// One request on its way through a handler, after the gate.
struct Ctx {
  App& app;
  const Request& req;
  std::string path;
  Params query;
  Params form;                                ///< the body of a form POST
  std::optional<Principal> who;               ///< the signed-in account (set for every non-public route)
  Target target;                              ///< {code} and {session} of the route
  std::map<std::string, std::string> params;  ///< every {name} of the route

  const std::string& address() const { return req.remote_address; }
  std::string user() const { return who ? who->account.name : ""; }
  void audit(const std::string& action, const std::string& result) const {
    app.audit(user(), target.patient, target.session, action, result, address());
  }
};

using Handler = Response (*)(Ctx&);

struct Route {
  const char* method;
  const char* pattern;  ///< "/patients/{code}/sessions/{session}"
  Access access;
  Handler handler;
};

/// The route table (routes.cpp), in match order.
const std::vector<Route>& routes();

// Responses.
Response html_response(int status, std::string body);
Response json_response(int status, std::string body);
Response text_response(int status, const std::string& text);
Response redirect(const std::string& location);
/// The 404 page: the same bytes for a patient that is not assigned and one that does not exist.
Response not_found();

// Handlers.
Response login_page(Ctx&);
Response login_submit(Ctx&);
Response logout(Ctx&);
Response account_page(Ctx&);
Response password_submit(Ctx&);
Response patients_page(Ctx&);
Response patient_page(Ctx&);
Response note_submit(Ctx&);
Response settings_submit(Ctx&);
Response session_page(Ctx&);
Response replay_chunk(Ctx&);
Response export_download(Ctx&);
Response report_download(Ctx&);
Response live_list_page(Ctx&);
Response live_page(Ctx&);
Response live_events(Ctx&);
Response admin_page(Ctx&);
Response admin_submit(Ctx&);
Response asset(Ctx&);
Response home(Ctx&);

/// The login page for a request that needs signing in (status 401), with `next` the path to return to.
Response login_required(Ctx&);

}  // namespace armtrack::portal::detail
