#include "link_fixture.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "common/process.hpp"

namespace armtrack::link::testing {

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

std::string run(const std::string& cmd, int expect_rc) {
  int rc = 0;
  const std::string out = armtrack::testing::run_command(cmd, &rc);
  EXPECT_EQ(rc, expect_rc) << cmd << "\n" << out;
  return out;
}

bool wait_until(const std::function<bool()>& ok, std::chrono::seconds timeout) {
  return wanemu::wait_until(ok, std::chrono::duration_cast<std::chrono::milliseconds>(timeout));
}

void expect_identical(const std::string& home_db, const std::string& hospital_db) {
  for (const auto& d : wanemu::differences(home_db, hospital_db)) ADD_FAILURE() << d;
}

}  // namespace armtrack::link::testing
