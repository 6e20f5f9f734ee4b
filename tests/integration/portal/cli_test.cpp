// armtrack portal as a user runs it: accounts on the command line, the refusal to listen beyond
// loopback without a certificate and an admin, the loopback demo's first start, audit verify.
#include <sys/stat.h>

#include <fstream>
#include <thread>

#include "app_fixture.hpp"
#include "common/process.hpp"

namespace armtrack::portal::testing {
namespace {

using armtrack::testing::bin_dir;
using armtrack::testing::run_command;
using namespace std::chrono_literals;

class Cli : public ::testing::Test {
 protected:
  std::string portal(const std::string& args, const std::string& input = "") {
    const std::string cmd = (input.empty() ? "" : "printf '%s\\n' '" + input + "' | ") + bin_dir() +
                            "/armtrack portal " + args + " --state-dir " + dir.path.string();
    return run_command(cmd, &rc);
  }
  store::testing::TempDir dir;
  int rc = 0;
};

TEST_F(Cli, adds_accounts_with_the_password_policy) {
  auto out = portal("user add ann --role clinician --password-stdin", "too short");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("at least 12"), std::string::npos) << out;
  out = portal("user add ann --password-stdin", "unbelievable");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("10,000 most common"), std::string::npos) << out;
  out = portal("user add ann --password-stdin", "violet tram ladder");
  EXPECT_EQ(rc, 0) << out;
  out = portal("user add ann --password-stdin", "violet tram ladder");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("already"), std::string::npos);
  out = portal("user assign ann P001");
  EXPECT_EQ(rc, 0) << out;
  out = portal("user assign ann 'bad code!'");
  EXPECT_EQ(rc, 2);
  out = portal("user list");
  EXPECT_NE(out.find("ann"), std::string::npos);
  EXPECT_NE(out.find("P001"), std::string::npos);
  EXPECT_EQ(out.find("argon2"), std::string::npos);  // no hash on screen
  portal("user disable ann");
  EXPECT_NE(portal("user list").find("disabled"), std::string::npos);
  portal("user unassign ann P001");
  EXPECT_EQ(portal("user list").find("P001"), std::string::npos);
}

TEST_F(Cli, refuses_to_listen_beyond_loopback_without_a_certificate_and_an_admin) {
  make_store(dir.path / "store.db", {"P1"});
  const auto db = " --db " + (dir.path / "store.db").string();
  auto out = portal("--listen 0.0.0.0 --port 0" + db);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("without a certificate"), std::string::npos) << out;
  run_command(
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 -subj /CN=portal "
      "-keyout " +
      (dir.path / "k.pem").string() + " -out " + (dir.path / "c.pem").string());
  const auto tls = " --cert " + (dir.path / "c.pem").string() + " --key " + (dir.path / "k.pem").string();
  out = portal("--listen 0.0.0.0 --port 0" + db + tls);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("without an admin account"), std::string::npos) << out;
}

TEST_F(Cli, the_loopback_demo_makes_a_certificate_and_a_first_admin) {
  make_store(dir.path / "store.db", {"P1", "P2"});
  const auto port_file = dir.path / "port";
  armtrack::testing::Process p({bin_dir() + "/armtrack-portal", "--db", (dir.path / "store.db").string(),
                                "--state-dir", dir.path.string(), "--port", "0", "--port-file",
                                port_file.string(), "--no-live", "--no-smooth"});
  for (int i = 0; i < 100 && !std::filesystem::exists(port_file); ++i) std::this_thread::sleep_for(100ms);
  ASSERT_TRUE(std::filesystem::exists(port_file));
  const auto pw_file = dir.path / "initial-admin-password";
  ASSERT_TRUE(std::filesystem::exists(pw_file));
  struct stat st {};
  ::stat(pw_file.c_str(), &st);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_TRUE(std::filesystem::exists(dir.path / "demo-cert.pem"));
  std::ifstream in(pw_file);
  std::string pw;
  std::getline(in, pw);
  EXPECT_GE(pw.size(), 20u);
  std::string port;
  std::ifstream(port_file) >> port;
  const auto head =
      run_command("curl -sk -o /dev/null -w '%{http_code}' https://127.0.0.1:" + port + "/login");
  EXPECT_EQ(head, "200");
  p.signal(SIGINT);
  EXPECT_EQ(p.wait(10s), 0);
  EXPECT_NE(portal("user list").find("admin"), std::string::npos);
  EXPECT_NE(portal("user list").find("P1,P2"), std::string::npos);
}

TEST_F(Cli, audit_verify_names_the_first_changed_row) {
  portal("user add ann --password-stdin", "violet tram ladder");
  portal("user assign ann P1");
  portal("user assign ann P2");
  auto out = portal("audit verify");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("intact: 3 rows"), std::string::npos) << out;
  run_command("python3 -c \"import sqlite3; c = sqlite3.connect('" + (dir.path / "index.db").string() +
              "'); c.execute('DROP TRIGGER audit_no_update'); c.execute(\\\"UPDATE audit SET patient = 'P9' "
              "WHERE id = 2\\\"); "
              "c.commit()\"");
  out = portal("audit verify");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("row 2 was changed"), std::string::npos) << out;
  out = portal("audit show");
  EXPECT_NE(out.find("account assign"), std::string::npos) << out;
}

}  // namespace
}  // namespace armtrack::portal::testing
