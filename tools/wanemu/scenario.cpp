#include "scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

namespace armtrack::wanemu {

std::string bin(const std::string& name) {
  const char* d = std::getenv("ARMTRACK_BIN_DIR");
  return (d && *d ? std::string(d) : live::self_dir()) + "/armtrack-" + name;
}

std::string bus_config(const std::string& path, int domain) {
  std::ofstream(path) << "<CycloneDDS><Domain Id=\"" << domain
                      << "\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces></General>"
                         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60"
                         "</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>\n";
  return "file://" + path;
}

Process start(const std::string& name, std::vector<std::string> argv, const std::string& log,
              const std::map<std::string, std::string>& env) {
  if (!env.empty()) {
    std::vector<std::string> pre = {"/usr/bin/env"};
    for (const auto& [k, v] : env) pre.push_back(k + "=" + v);
    argv.insert(argv.begin(), pre.begin(), pre.end());
  }
  return std::make_unique<live::Child>(name, argv, log);
}

std::vector<std::string> home_command(const std::string& patient, const std::string& bundle, int port,
                                      const std::string& dir, double session_s, int seed,
                                      int send_timeout_s) {
  return {bin("home"),
          "--patient",
          patient,
          "--pki",
          bundle,
          "--hospital",
          Testbed::kHospitalIp,
          "--hospital-port",
          std::to_string(port),
          "--db",
          dir + "/home.db",
          "--logs",
          dir,
          "--simulate",
          "circle",
          "--sessions",
          "1",
          "--session-duration",
          std::to_string(session_s),
          "--seed",
          std::to_string(seed),
          "--exit-when-sent",
          "--send-timeout",
          std::to_string(send_timeout_s)};
}

bool wait_until(const std::function<bool()>& ok, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return ok();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json status(const std::string& file) {
  const auto j = nlohmann::json::parse(read_file(file), nullptr, false);
  return j.is_discarded() ? nlohmann::json::object() : j;
}

nlohmann::json patient_status(const std::string& file, const std::string& patient) {
  const auto j = status(file);
  if (j.contains("patients"))
    for (const auto& p : j["patients"])
      if (p["patient"] == patient) return p;
  return nlohmann::json::object();
}

std::map<std::string, std::vector<store::StreamDigest>> digests(const std::string& db) {
  std::map<std::string, std::vector<store::StreamDigest>> out;
  store::Database d(db, store::OpenOptions::watcher());
  store::ReplicationSource src(db);
  for (const auto& s : d.list_sessions()) {
    auto m = src.manifest(s.key, true);
    if (!m.final) m.streams.clear();  // an open session has no checksums
    out[s.meta.session_id] = m.streams;
  }
  return out;
}

std::vector<std::string> differences(const std::string& home_db, const std::string& hospital_db) {
  std::vector<std::string> out;
  const auto home = digests(home_db), hospital = digests(hospital_db);
  if (home.empty()) out.push_back(home_db + " holds no session");
  for (const auto& [id, streams] : home) {
    const auto it = hospital.find(id);
    if (it == hospital.end()) {
      out.push_back("session " + id + " is not at the hospital");
      continue;
    }
    if (it->second.size() != streams.size())
      out.push_back("session " + id + ": other streams at the hospital");
    for (std::size_t i = 0; i < std::min(streams.size(), it->second.size()); ++i) {
      const auto &a = streams[i], &b = it->second[i];
      if (a.stream != b.stream || a.rows != b.rows || a.checksum != b.checksum)
        out.push_back("session " + id + " " + a.stream + ": home " + std::to_string(a.rows) +
                      " rows, hospital " + std::to_string(b.rows) +
                      (a.checksum == b.checksum ? "" : ", checksums differ"));
    }
  }
  return out;
}

std::string newest_session(const std::string& db, const std::string& patient) {
  try {
    store::Database d(db, store::OpenOptions::watcher());
    std::string id;
    for (const auto& s : d.list_sessions())
      if (s.meta.patient_id == patient) id = s.meta.session_id;
    return id;
  } catch (const std::exception&) {
    return {};
  }
}

std::int64_t session_rows(const std::string& db, const std::string& patient, const std::string& session_id) {
  try {
    store::Database d(db, store::OpenOptions::watcher());
    const std::string id = session_id.empty() ? newest_session(db, patient) : session_id;
    const auto s = d.find_session(id);
    if (id.empty() || !s) return -1;
    std::int64_t n = 0;
    for (const auto& t : d.topic_stats(s->key)) n += t.count;
    return n;
  } catch (const std::exception&) {
    return -1;
  }
}

std::vector<double> delays(const std::string& delay_log, const std::string& patient,
                           const std::vector<std::pair<std::int64_t, std::int64_t>>& excluded) {
  std::vector<double> out;
  std::ifstream in(delay_log);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string t, p, meas, ms;
    if (!std::getline(s, t, ',') || !std::getline(s, p, ',') || !std::getline(s, meas, ',') ||
        !std::getline(s, ms))
      continue;
    if (p != patient || t.empty() || !std::isdigit(static_cast<unsigned char>(t[0]))) continue;
    const std::int64_t recv = std::stoll(t);
    const bool skip = std::any_of(excluded.begin(), excluded.end(),
                                  [&](const auto& w) { return recv >= w.first && recv < w.second; });
    if (!skip) out.push_back(std::stod(ms));
  }
  return out;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::max(1.0, std::ceil(p * static_cast<double>(v.size())))) - 1;
  return v[std::min(k, v.size() - 1)];
}

bool file_contains(const std::string& path, const std::string& needle) {
  return read_file(path).find(needle) != std::string::npos;
}

}  // namespace armtrack::wanemu
