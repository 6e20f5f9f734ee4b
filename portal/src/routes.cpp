// The route table: every URL the portal answers, what it needs (authz.hpp) and its handler. A URL
// not in this table is 404; a known path with another method is 405.
#include "handlers.hpp"

namespace armtrack::portal::detail {

const std::vector<Route>& routes() {
  static const std::vector<Route> kRoutes = {
      {"GET", "/", Access::kPublic, home},
      {"GET", "/login", Access::kPublic, login_page},
      {"POST", "/login", Access::kPublic, login_submit},
      {"GET", "/assets/{*}", Access::kPublic, asset},
      {"POST", "/logout", Access::kSignedIn, logout},
      {"GET", "/account", Access::kSignedIn, account_page},
      {"POST", "/account/password", Access::kSignedIn, password_submit},
      {"GET", "/patients", Access::kSignedIn, patients_page},
      {"GET", "/live", Access::kSignedIn, live_list_page},
      {"GET", "/patients/{code}", Access::kPatient, patient_page},
      {"POST", "/patients/{code}/notes", Access::kPatient, note_submit},
      {"POST", "/patients/{code}/settings", Access::kPatient, settings_submit},
      {"GET", "/patients/{code}/live", Access::kPatient, live_page},
      {"GET", "/patients/{code}/live/events", Access::kPatient, live_events},
      {"GET", "/patients/{code}/sessions/{session}", Access::kPatient, session_page},
      {"GET", "/patients/{code}/sessions/{session}/replay", Access::kPatient, replay_chunk},
      {"GET", "/patients/{code}/sessions/{session}/report.html", Access::kPatient, report_download},
      {"GET", "/patients/{code}/sessions/{session}/export/{format}", Access::kPatient, export_download},
      {"GET", "/admin/accounts", Access::kAdmin, admin_page},
      {"POST", "/admin/accounts", Access::kAdmin, admin_submit},
  };
  return kRoutes;
}

}  // namespace armtrack::portal::detail
