#include "link_fixture.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/process.hpp"

namespace armtrack::link::testing {

std::string bin(const std::string& name) { return armtrack::testing::bin_dir() + "/armtrack-" + name; }

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string bus_config(const std::string& path, int domain) {
  std::ofstream(path) << "<CycloneDDS><Domain Id=\"" << domain
                      << "\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces></General>"
                         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60"
                         "</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>\n";
  return "file://" + path;
}

std::string run(const std::string& cmd, int expect_rc) {
  int rc = 0;
  const std::string out = armtrack::testing::run_command(cmd, &rc);
  EXPECT_EQ(rc, expect_rc) << cmd << "\n" << out;
  return out;
}

bool wait_until(const std::function<bool()>& ok, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return ok();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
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

void expect_identical(const std::string& home_db, const std::string& hospital_db) {
  const auto home = digests(home_db), hospital = digests(hospital_db);
  EXPECT_FALSE(home.empty()) << home_db << " holds no session";
  for (const auto& [id, streams] : home) {
    ASSERT_EQ(hospital.count(id), 1u) << "session " << id << " is not at the hospital";
    const auto& there = hospital.at(id);
    ASSERT_EQ(there.size(), streams.size()) << id;
    for (std::size_t i = 0; i < streams.size(); ++i) {
      EXPECT_EQ(there[i].stream, streams[i].stream) << id;
      EXPECT_EQ(there[i].rows, streams[i].rows) << id << " " << streams[i].stream;
      EXPECT_EQ(there[i].checksum, streams[i].checksum) << id << " " << streams[i].stream;
    }
  }
}

Process start(const std::string& name, const std::vector<std::string>& argv, const std::string& log,
              const std::map<std::string, std::string>& env) {
  std::vector<std::string> a;
  if (!env.empty()) {
    a.push_back("/usr/bin/env");
    for (const auto& [k, v] : env) a.push_back(k + "=" + v);
  }
  a.insert(a.end(), argv.begin(), argv.end());
  return std::make_unique<live::Child>(name, a, log);
}

}  // namespace armtrack::link::testing
