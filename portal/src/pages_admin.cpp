// The accounts page for admins: accounts, roles, assignments; assign, unassign, disable, enable.
// Adding accounts and setting passwords stays on the command line (armtrack portal user ...), where
// the password is typed by the person who will use it.
#include <armtrack/qos/profiles.hpp>

#include "html.hpp"

namespace armtrack::portal::detail {

namespace {
std::string button(const Ctx& c, const std::string& action, const std::string& account,
                   const std::string& patient, const std::string& label) {
  return "<form method=\"post\" action=\"/admin/accounts\" class=\"inline\">" + csrf_field(c) +
         "<input type=\"hidden\" name=\"action\" value=\"" + action +
         "\"><input type=\"hidden\" name=\"account\" "
         "value=\"" +
         esc(account) + "\">" +
         (patient.empty() ? "" : "<input type=\"hidden\" name=\"patient\" value=\"" + esc(patient) + "\">") +
         "<button type=\"submit\" class=\"small\">" + label + "</button></form>";
}
}  // namespace

Response admin_page(Ctx& c) {
  std::string rows, names;
  for (const auto& a : c.app.index().accounts()) {
    names += "<option>" + esc(a.name) + "</option>";
    std::string assigned;
    for (const auto& p : c.app.index().assigned(a.id))
      assigned += "<li>" + esc(p) + " " +
                  button(c, "unassign", a.name, p, "Unassign <span class=\"sr\">" + esc(p) + "</span>") +
                  "</li>";
    rows += "<tr><th scope=\"row\">" + esc(a.name) + "</th><td>" + to_string(a.role) + "</td><td>" +
            (a.disabled ? "<span class=\"warn\">disabled</span>" : "active") + " " +
            (a.id == c.who->account.id ? std::string("(you)")
                                       : button(c, a.disabled ? "enable" : "disable", a.name, "",
                                                a.disabled ? "Enable" : "Disable")) +
            "</td><td><ul class=\"plain\">" + assigned + "</ul></td></tr>\n";
  }
  std::string options;
  for (const auto& p : c.app.index().patients()) options += "<option>" + esc(p.code) + "</option>";
  std::string b =
      "<h1>Accounts</h1>\n<table class=\"grid\"><caption class=\"sr\">Accounts</caption><thead><tr>"
      "<th scope=\"col\">Account</th><th scope=\"col\">Role</th><th scope=\"col\">State</th>"
      "<th scope=\"col\">Patients</th></tr></thead><tbody>\n" +
      rows +
      "</tbody></table>\n"
      "<h2>Assign a patient</h2>\n<form method=\"post\" action=\"/admin/accounts\" class=\"settings\">" +
      csrf_field(c) +
      "<input type=\"hidden\" name=\"action\" value=\"assign\"><div><label for=\"a-account\">"
      "Account</label><input id=\"a-account\" name=\"account\" list=\"names\" required "
      "maxlength=\"64\"><datalist id=\"names\">" +
      names +
      "</datalist></div><div>"
      "<label for=\"a-patient\">Patient code</label><input id=\"a-patient\" name=\"patient\" list=\"codes\" "
      "required maxlength=\"64\"><datalist id=\"codes\">" +
      options +
      "</datalist></div>"
      "<button type=\"submit\">Assign</button></form>\n<p class=\"note\">New accounts and passwords: "
      "<code>armtrack portal user add NAME --role clinician</code> on the portal's machine.</p>\n";
  c.audit("view accounts", "ok");
  return html_response(200, layout(c, {"Accounts", "admin", b, {}}));
}

Response admin_submit(Ctx& c) {
  const auto get = [&](const char* k) { return c.form.get(k) ? *c.form.get(k) : std::string(); };
  const auto action = get("action");
  const auto account = c.app.index().account(get("account"));
  if (!account) return text_response(400, "There is no account named '" + get("account") + "'.");
  const auto patient = get("patient");
  if (action == "assign" || action == "unassign") {
    if (!qos::valid_patient_code(patient))
      return text_response(400, "A patient code has 1 to 64 of A-Z a-z 0-9 _ -, got '" + patient + "'.");
    if (action == "assign") {
      c.app.index().ensure_patient(patient, c.app.now_ns());
      c.app.index().assign(account->id, patient);
    } else {
      c.app.index().unassign(account->id, patient);
    }
  } else if (action == "disable" || action == "enable") {
    if (account->id == c.who->account.id)
      return text_response(400, "You cannot disable your own account here.");
    c.app.index().set_disabled(account->id, action == "disable");
    if (action == "disable") c.app.index().delete_web_sessions_of(account->id);
  } else {
    return text_response(400, "Unknown action '" + action + "'.");
  }
  c.app.audit(c.user(), patient, "", "admin " + action + " " + account->name, "ok", c.address());
  return redirect("/admin/accounts");
}

Response asset(Ctx& c) {
  const auto& rel = c.params.at("*");
  const auto base = c.app.options().assets;
  const auto file = (base / rel).lexically_normal();
  auto root = base.lexically_normal().string();
  if (root.empty() || root.back() != '/') root += '/';  // "web2/x" does not start with "web/"
  if (file.string().rfind(root, 0) != 0 || !std::filesystem::is_regular_file(file)) return not_found();
  const auto ext = file.extension().string();
  const char* type = ext == ".js"    ? "text/javascript; charset=utf-8"
                     : ext == ".css" ? "text/css; charset=utf-8"
                     : ext == ".svg" ? "image/svg+xml"
                     : ext == ".png" ? "image/png"
                                     : "text/plain; charset=utf-8";
  Response r;
  r.file = file;
  r.file_length = std::filesystem::file_size(file);
  r.set("Content-Type", type);
  r.set("Cache-Control", "private, max-age=300");
  return r;
}

}  // namespace armtrack::portal::detail
