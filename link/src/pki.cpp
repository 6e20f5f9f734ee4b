#include <armtrack/link/pki.hpp>
#include <armtrack/qos/profiles.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>

#include "openssl_util.hpp"

namespace armtrack::link::pki {

namespace fs = std::filesystem;
using namespace detail;

namespace {

std::string ca_dir(const std::string& dir) { return dir + "/ca"; }
std::string home_dir(const std::string& dir, const std::string& p) { return dir + "/homes/" + p; }

std::string domain_rule(std::int64_t domain) {
  return "<domains><id>" + std::to_string(domain) + "</id></domains>";
}

// Governance: every protection ENCRYPT except whole-message RTPS protection (submessage and payload
// encryption already cover the data; measured cost in FACTS.md), no unauthenticated participant,
// join access control on, every topic read- and write-controlled.
std::string governance_xml(std::int64_t domain) {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<!-- armtrack link governance (armtrack pki init): authenticated, access-controlled, encrypted. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      )" +
         domain_rule(domain) +
         R"(
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string topics(const std::vector<std::string>& names) {
  std::string s = "<topics>";
  for (const auto& n : names) s += "<topic>" + n + "</topic>";
  return s + "</topics>";
}

// One grant: publish `pub` and subscribe `sub` in `partition` of `domain`, nothing else.
std::string permissions_xml(const std::string& grant, const std::string& subject,
                            const std::string& not_before, const std::string& not_after, std::int64_t domain,
                            const std::vector<std::string>& pub, const std::vector<std::string>& sub,
                            const std::string& partition) {
  const std::string parts = "<partitions><partition>" + partition + "</partition></partitions>";
  return R"(<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")" +
         grant + R"(">
      <subject_name>)" +
         subject + R"(</subject_name>
      <validity><not_before>)" +
         not_before + "</not_before><not_after>" + not_after + R"(</not_after></validity>
      <allow_rule>
        )" +
         domain_rule(domain) + R"(
        <publish>)" +
         topics(pub) + parts + R"(</publish>
        <subscribe>)" +
         topics(sub) + parts + R"(</subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
}

std::vector<std::string> home_topics() { return {std::begin(kHomePublishes), std::end(kHomePublishes)}; }
std::vector<std::string> hospital_topics() {
  return {std::begin(kHospitalPublishes), std::end(kHospitalPublishes)};
}

std::int64_t read_domain(const std::string& dir) {
  const std::string g = read_text(dir + "/governance.xml");
  const auto a = g.find("<id>"), b = g.find("</id>");
  if (a == std::string::npos || b == std::string::npos)
    throw PkiError(dir + "/governance.xml names no domain id");
  return std::stoll(g.substr(a + 4, b - a - 4));
}

/// A bundle folder: the CAs' certificates, the governance, an identity and its signed permissions.
/// `permissions` renders the permissions document for the new certificate's subject.
void write_bundle(const std::string& dir, const std::string& out, const Name& name, std::int64_t days,
                  const std::function<std::string(const std::string& subject)>& permissions_for) {
  fs::create_directories(out);
  const Cert id_ca = read_cert(ca_dir(dir) + "/identity_ca.pem");
  const Key id_ca_key = read_key(ca_dir(dir) + "/identity_ca_key.pem");
  const Cert perm_ca = read_cert(ca_dir(dir) + "/permissions_ca.pem");
  const Key perm_ca_key = read_key(ca_dir(dir) + "/permissions_ca_key.pem");
  const Key key = new_key();
  const Cert cert = new_leaf(key, name, days, random_serial(), id_ca, id_ca_key);
  write_key(out + "/key.pem", key);
  write_cert(out + "/cert.pem", cert);
  write_cert(out + "/identity_ca.pem", id_ca);
  write_cert(out + "/permissions_ca.pem", perm_ca);
  fs::copy_file(dir + "/governance.p7s", out + "/governance.p7s", fs::copy_options::overwrite_existing);
  // The permissions name the subject exactly as the certificate prints it (RFC 2253, no spaces after
  // the commas: FACTS.md found other spellings refused).
  const std::string permissions = permissions_for(subject_of(cert));
  write_text(out + "/permissions.xml", permissions);
  smime_sign(permissions, out + "/permissions.p7s", perm_ca, perm_ca_key);
}

std::string random_link_id() {
  const std::uint64_t v = random_serial();
  char b[17];
  std::snprintf(b, sizeof b, "%012llx", static_cast<unsigned long long>(v & 0xffffffffffffull));
  return b;
}

std::string organisation_of(const std::string& dir) {
  const std::string s = subject_of(read_cert(ca_dir(dir) + "/identity_ca.pem"));
  const auto o = s.find("O=");
  if (o == std::string::npos) return "armtrack";
  const auto end = s.find(',', o);
  return s.substr(o + 2, end == std::string::npos ? std::string::npos : end - o - 2);
}

}  // namespace

std::string utc_text(std::int64_t seconds_from_now) {
  const std::time_t t = std::time(nullptr) + static_cast<std::time_t>(seconds_from_now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", &tm);
  return b;
}

void init(const InitOptions& o) {
  if (fs::exists(o.dir + "/ca/identity_ca_key.pem"))
    throw PkiError(o.dir + " already holds a PKI (ca/identity_ca_key.pem): refusing to replace its CAs");
  fs::create_directories(ca_dir(o.dir));
  fs::permissions(ca_dir(o.dir), fs::perms::owner_all);
  const Key id_key = new_key(), perm_key = new_key();
  const Cert id_ca =
      new_ca(id_key, {o.organisation, "link", o.organisation + " identity CA"}, o.ca_days, random_serial());
  const Cert perm_ca = new_ca(perm_key, {o.organisation, "link", o.organisation + " permissions CA"},
                              o.ca_days, random_serial());
  write_key(ca_dir(o.dir) + "/identity_ca_key.pem", id_key);
  write_key(ca_dir(o.dir) + "/permissions_ca_key.pem", perm_key);
  write_cert(ca_dir(o.dir) + "/identity_ca.pem", id_ca);
  write_cert(ca_dir(o.dir) + "/permissions_ca.pem", perm_ca);
  write_crl(ca_dir(o.dir) + "/crl.pem", new_crl(id_ca, id_key, {}, o.ca_days));
  const std::string gov = governance_xml(o.domain);
  write_text(o.dir + "/governance.xml", gov);
  smime_sign(gov, o.dir + "/governance.p7s", perm_ca, perm_key);
  // Cyclone lets the participant with the lower GUID open the authentication handshake, and a secure
  // participant's GUID starts with the hash of its certificate's subject. A hospital named so that
  // its hash is near the top makes every home open it: the hospital is then always the side that
  // checks the home's certificate, and says in its log which home it refused and why.
  Name name{o.organisation, "hospital", "hospital"};
  for (std::uint32_t nonce = 0; subject_hash_prefix(name) < 0xFFFF0000u; ++nonce) {
    char b[32];
    std::snprintf(b, sizeof b, "hospital-%x", nonce);
    name.common = b;
  }
  write_bundle(o.dir, o.dir + "/hospital", name, o.days, [&](const std::string& subject) {
    return permissions_xml("hospital", subject, utc_text(-3600), utc_text(o.days * 86400), o.domain,
                           hospital_topics(), home_topics(), "home.*");
  });
  fs::copy_file(ca_dir(o.dir) + "/crl.pem", o.dir + "/hospital/crl.pem",
                fs::copy_options::overwrite_existing);
  fs::create_directories(o.dir + "/homes");
}

std::string enroll(const EnrollOptions& o) {
  if (!qos::valid_patient_code(o.patient))
    throw PkiError("patient code '" + o.patient + "' is not valid: expected [A-Za-z0-9_-]{1,64}");
  if (!fs::exists(ca_dir(o.dir) + "/identity_ca_key.pem"))
    throw PkiError(o.dir + " holds no PKI (run `armtrack pki init --dir " + o.dir + "` first)");
  const std::string out = home_dir(o.dir, o.patient);
  if (fs::exists(out + "/revoked"))
    throw PkiError("home " + o.patient + " was revoked (" + out +
                   "/revoked); remove that file to enroll it again");
  // A renewal keeps the home's link id, so that the hospital knows it as before.
  std::string id = link_id_of(out);
  if (id.empty()) id = random_link_id();
  const Name name{organisation_of(o.dir), "home", "home-" + id};
  const std::string nb = o.not_before.empty() ? utc_text(-3600) : o.not_before;
  const std::string na = o.not_after.empty() ? utc_text(o.days * 86400) : o.not_after;
  const std::int64_t domain = read_domain(o.dir);
  write_bundle(o.dir, out, name, o.days, [&](const std::string& subject) {
    return permissions_xml("home_" + id, subject, nb, na, domain, home_topics(), hospital_topics(),
                           wan_partition(id));
  });
  write_text(out + "/link-id", id + "\n");
  write_text(out + "/patient", o.patient + "\n");  // for the people installing it; never sent
  return out;
}

void revoke(const std::string& dir, const std::string& patient) {
  const std::string home = home_dir(dir, patient);
  if (!fs::exists(home + "/cert.pem")) throw PkiError("no home " + patient + " is enrolled in " + dir);
  write_text(home + "/revoked", utc_text(0) + "\n");
  std::vector<std::uint64_t> serials;
  for (const auto& e : fs::directory_iterator(dir + "/homes"))
    if (fs::exists(e.path() / "revoked") && fs::exists(e.path() / "cert.pem"))
      serials.push_back(serial_of(read_cert((e.path() / "cert.pem").string())));
  const Cert ca = read_cert(ca_dir(dir) + "/identity_ca.pem");
  const Key key = read_key(ca_dir(dir) + "/identity_ca_key.pem");
  // Valid as long as a CA is: an expired CRL would make OpenSSL refuse every home.
  write_crl(ca_dir(dir) + "/crl.pem", new_crl(ca, key, serials, InitOptions{}.ca_days));
  fs::copy_file(ca_dir(dir) + "/crl.pem", dir + "/hospital/crl.pem", fs::copy_options::overwrite_existing);
}

std::string certificate_subject(const std::string& cert_pem) { return subject_of(read_cert(cert_pem)); }

std::string link_id_of(const std::string& bundle_dir) {
  std::error_code ec;
  if (!fs::exists(bundle_dir + "/link-id", ec)) return {};
  std::string id = read_text(bundle_dir + "/link-id");
  while (!id.empty() && (id.back() == '\n' || id.back() == '\r' || id.back() == ' ')) id.pop_back();
  return id;
}

std::string wan_partition(const std::string& link_id) { return "home." + link_id; }

std::string permissions_not_after(const std::string& file) {
  const std::string t = read_text(file);
  const auto a = t.find("<not_after>"), b = t.find("</not_after>");
  if (a == std::string::npos || b == std::string::npos || b < a) return {};
  return t.substr(a + 11, b - a - 11);
}

std::vector<Enrollment> list(const std::string& dir) {
  std::vector<Enrollment> out;
  std::error_code ec;
  if (!fs::exists(dir + "/homes", ec)) return out;
  const std::string now = utc_text(0);
  for (const auto& e : fs::directory_iterator(dir + "/homes")) {
    if (!fs::exists(e.path() / "cert.pem")) continue;
    Enrollment en;
    en.patient = e.path().filename().string();
    en.link_id = link_id_of(e.path().string());
    en.subject = certificate_subject((e.path() / "cert.pem").string());
    en.permissions_until = permissions_not_after((e.path() / "permissions.xml").string());
    en.revoked = fs::exists(e.path() / "revoked");
    en.expired = !en.permissions_until.empty() && en.permissions_until <= now;
    out.push_back(std::move(en));
  }
  std::sort(out.begin(), out.end(),
            [](const Enrollment& a, const Enrollment& b) { return a.patient < b.patient; });
  return out;
}

std::vector<std::string> enrolled_patients(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : list(dir))
    if (!e.revoked) out.push_back(e.patient);
  return out;
}

}  // namespace armtrack::link::pki
