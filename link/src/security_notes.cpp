#include <armtrack/link/pki.hpp>
#include <armtrack/link/security_notes.hpp>
#include <armtrack/link/wan_config.hpp>

#include <chrono>
#include <regex>
#include <vector>

namespace armtrack::link {

namespace {

// Cyclone's wording (0.10.2's builtin plugins and DDSI) -> what a person reading the log needs: who,
// refused by whom, why, what to do. The subject is filled in where the line names it or discovery
// told it.
struct Rule {
  std::regex pattern;
  const char* words;  // "%s" = the subject (or "a participant" when unknown)
};

const std::vector<Rule>& rules() {
  static const std::vector<Rule> r = {
      {std::regex("Permissions validity period expired for ([^ ]+)"),
       "refused %s: its DDS permissions have expired (renew them: armtrack pki enroll)"},
      {std::regex("[Pp]ermissions.*not yet valid|validity period.*not yet"),
       "refused %s: its DDS permissions are not valid yet (check the clocks)"},
      {std::regex("certificate (verify|verification).*(revoked)|certificate revoked"),
       "refused %s: its certificate has been revoked (armtrack pki revoke)"},
      {std::regex("certificate signature failure|unable to get local issuer|self.signed certificate|"
                  "Certificate verification error"),
       "refused %s: its certificate is not signed by the identity CA trusted here (another PKI?)"},
      {std::regex("certificate has expired|[Cc]ertificate expired"),
       "refused %s: its certificate has expired (renew it: armtrack pki enroll)"},
      {std::regex("Not Allowed By Security|not allowed|access.*denied", std::regex::icase),
       "refused by DDS Security: %s's permissions do not allow this (partition or topic outside its grant)"},
      {std::regex(
           "[Hh]andshake.*failed|Validate remote identity failed|Begin handshake (reply|request) failed"),
       "authentication with %s failed (DDS Security handshake)"},
      {std::regex("remote participant.*not allowed|Plugin does not allow remote participant"),
       "refused %s: the hospital's access control does not allow it to join"},
  };
  return r;
}

// "/O=armtrack/OU=home/CN=home-1f" (OpenSSL's one-line form) -> "CN=home-1f,OU=home,O=armtrack".
std::string rfc2253(const std::string& slashed) {
  if (slashed.empty() || slashed[0] != '/') return slashed;  // already "CN=..,O=.."
  std::vector<std::string> parts;
  std::size_t at = 1;
  while (at < slashed.size()) {
    const std::size_t next = slashed.find('/', at);
    parts.push_back(slashed.substr(at, next == std::string::npos ? std::string::npos : next - at));
    if (next == std::string::npos) break;
    at = next + 1;
  }
  std::string out;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) out += (out.empty() ? "" : ",") + *it;
  return out;
}

std::string subject_in(const std::string& line, const std::map<std::string, std::string>& subjects) {
  // Cyclone's authentication names the certificate it refused: "...; subject: /O=../CN=..(code: N)".
  static const std::regex slashed("subject: (/[^(]+)");
  static const std::regex cn("(CN=[^ ,)(\"]+(,[A-Z]+=[^ ,)(\"]+)*)");
  std::smatch m;
  if (std::regex_search(line, m, slashed)) return rfc2253(m[1]);
  if (std::regex_search(line, m, cn)) return m[1];
  for (const auto& [guid, subject] : subjects)
    if (line.find(guid) != std::string::npos) return subject;
  return {};
}

}  // namespace

std::string SecurityNotes::translate(const std::string& line,
                                     const std::map<std::string, std::string>& subjects) {
  for (const auto& r : rules()) {
    if (!std::regex_search(line, r.pattern)) continue;
    std::string who = subject_in(line, subjects);
    std::string words = r.words;
    const auto at = words.find("%s");
    if (at != std::string::npos) words.replace(at, 2, who.empty() ? "a participant" : "participant " + who);
    return words;
  }
  return {};
}

SecurityNotes::SecurityNotes(Say say, const std::string& bundle) : say_(std::move(say)) {
  if (!bundle.empty()) {
    const Bundle b{bundle};
    try {
      own_subject_ = pki::certificate_subject(b.certificate());
      own_permissions_until_ = pki::permissions_not_after(b.dir + "/permissions.xml");
    } catch (const std::exception&) {
      // Said when the participant is made: the bundle's own check names the file.
    }
  }
  sink_ = std::make_unique<dds::LogSink>([this](const dds::LogLine& l) { on_line(l); });
}

SecurityNotes::~SecurityNotes() { sink_.reset(); }

void SecurityNotes::on_line(const dds::LogLine& l) {
  const std::string line(l.text);
  std::string words;
  {
    std::lock_guard lk(mutex_);
    words = translate(line, subjects_);
    recent_.push_back(line);
    if (recent_.size() > 20) recent_.pop_front();
    if (!words.empty()) ++refusals_;
  }
  if (!words.empty()) {
    // The same refusal comes again at every retry of the handshake: said once a minute, with a count.
    const auto now = std::chrono::steady_clock::now();
    std::size_t again = 0;
    {
      std::lock_guard lk(mutex_);
      auto& [last, count] = said_[words];
      if (last != std::chrono::steady_clock::time_point{} && now - last < std::chrono::minutes(1)) {
        ++count;
        return;
      }
      again = count;
      last = now;
      count = 0;
    }
    say_(words + (again ? " (" + std::to_string(again) + " more times since it was last said)" : "") +
         " [Cyclone: " + line + "]");
  } else if (l.category & (DDS_LC_ERROR | DDS_LC_WARNING | DDS_LC_FATAL))
    say_("dds: " + line);
}

std::size_t SecurityNotes::refusals() const {
  std::lock_guard lk(mutex_);
  return refusals_;
}

std::string SecurityNotes::explain(const std::string& error) const {
  std::lock_guard lk(mutex_);
  std::string why;
  for (auto it = recent_.rbegin(); it != recent_.rend() && why.empty(); ++it) why = translate(*it, subjects_);
  const bool refused = error.find("Not Allowed By Security") != std::string::npos ||
                       error.find("dds_create_participant") != std::string::npos;
  if (!refused) return error;
  std::string who = own_subject_.empty() ? "this participant" : own_subject_;
  if (why.empty() && error.find("Not Allowed By Security") != std::string::npos)
    why = "this side's own DDS permissions (subject " + who +
          ") do not allow it: " + "a partition or topic outside its grant";
  if (why.empty() && !own_permissions_until_.empty() && own_permissions_until_ <= pki::utc_text(0))
    why = "this side's DDS permissions (subject " + who + ") expired on " + own_permissions_until_ +
          " UTC: renew them (armtrack pki enroll)";
  return why.empty() ? error : why + " (" + error + ")";
}

}  // namespace armtrack::link
