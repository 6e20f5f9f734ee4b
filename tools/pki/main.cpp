// armtrack pki init|enroll|revoke|list: the hospital's PKI for the link (link/pki.hpp).
#include <armtrack/link/pki.hpp>
#include <armtrack/live/options.hpp>

#include <cstdio>
#include <cstring>
#include <string>

using namespace armtrack;
namespace pki = armtrack::link::pki;

namespace {

constexpr const char* kUsage =
    "usage: armtrack pki COMMAND --dir DIR [options]   (armtrack pki COMMAND --help)\n"
    "  init     the hospital's CAs, governance, CRL and its own bundle (DIR/hospital)\n"
    "  enroll   a home: --patient CODE; writes its bundle to DIR/homes/CODE (again: a renewal)\n"
    "  revoke   a home: --patient CODE; its certificate goes into the CRL, the hospital stops serving it\n"
    "  list     the enrolled homes, their subjects and validity\n";

int init(int argc, char** argv) {
  pki::InitOptions o;
  live::Options opts("armtrack pki init", "Create the hospital's PKI for the link.");
  opts.add("dir", o.dir, "PKI folder to create (keep it private: it holds the CA keys)");
  opts.add("domain", o.domain, "the link's DDS domain id (armtrack home/hospital --wan-domain)");
  opts.add("organisation", o.organisation, "O= of every certificate");
  opts.add("ca-days", o.ca_days, "validity of the CAs and the CRL, days");
  opts.add("days", o.days, "validity of the hospital's own identity and permissions, days");
  if (auto st = opts.parse(argc, argv, 2); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  if (o.dir.empty()) return std::fprintf(stderr, "armtrack pki init: --dir is required\n"), 2;
  pki::init(o);
  std::printf("PKI created in %s: CAs in %s/ca (private), the hospital's bundle in %s/hospital\n",
              o.dir.c_str(), o.dir.c_str(), o.dir.c_str());
  return 0;
}

int enroll(int argc, char** argv) {
  pki::EnrollOptions o;
  live::Options opts("armtrack pki enroll", "Issue a home's identity and permissions (or renew them).");
  opts.add("dir", o.dir, "the hospital's PKI folder");
  opts.add("patient", o.patient, "the home's pseudonymous patient code");
  opts.add("days", o.days, "validity of its certificate and permissions, days");
  opts.add("not-before", o.not_before, "permissions valid from (UTC YYYY-MM-DDTHH:MM:SS; empty: now)");
  opts.add("not-after", o.not_after, "permissions valid until (UTC YYYY-MM-DDTHH:MM:SS; empty: now + days)");
  if (auto st = opts.parse(argc, argv, 2); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  if (o.dir.empty() || o.patient.empty())
    return std::fprintf(stderr, "armtrack pki enroll: --dir and --patient are required\n"), 2;
  const std::string out = pki::enroll(o);
  std::printf(
      "home %s enrolled: install %s at the home (armtrack home --pki FOLDER); subject %s, permissions until "
      "%s\n",
      o.patient.c_str(), out.c_str(), pki::certificate_subject(out + "/cert.pem").c_str(),
      pki::permissions_not_after(out + "/permissions.xml").c_str());
  return 0;
}

int revoke(int argc, char** argv) {
  std::string dir, patient;
  live::Options opts("armtrack pki revoke", "Shut a home out: CRL, and the hospital stops serving it.");
  opts.add("dir", dir, "the hospital's PKI folder");
  opts.add("patient", patient, "the home's patient code");
  if (auto st = opts.parse(argc, argv, 2); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  if (dir.empty() || patient.empty())
    return std::fprintf(stderr, "armtrack pki revoke: --dir and --patient are required\n"), 2;
  pki::revoke(dir, patient);
  std::printf(
      "home %s revoked: its certificate is in the CRL; a running hospital stops serving it within seconds\n",
      patient.c_str());
  return 0;
}

int list(int argc, char** argv) {
  std::string dir;
  live::Options opts("armtrack pki list", "The enrolled homes.");
  opts.add("dir", dir, "the hospital's PKI folder");
  if (auto st = opts.parse(argc, argv, 2); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  std::printf("%-12s %-44s %-20s %s\n", "PATIENT", "SUBJECT", "PERMISSIONS UNTIL", "STATE");
  for (const auto& e : pki::list(dir))
    std::printf("%-12s %-44s %-20s %s\n", e.patient.c_str(), e.subject.c_str(), e.permissions_until.c_str(),
                e.revoked   ? "revoked"
                : e.expired ? "expired"
                            : "enrolled");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help"))
    return std::printf("%s", kUsage), argc < 2 ? 2 : 0;
  const std::string cmd = argv[1];
  try {
    if (cmd == "init") return init(argc, argv);
    if (cmd == "enroll") return enroll(argc, argv);
    if (cmd == "revoke") return revoke(argc, argv);
    if (cmd == "list") return list(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack pki %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  std::fprintf(stderr, "armtrack pki: unknown command '%s'\n%s", cmd.c_str(), kUsage);
  return 2;
}
