#pragma once
// A small internet in network namespaces for the link's test and benchmark, made here and removed by
// the destructor (every name starts with the prefix):
//
//   PREFIX-homeK  192.168.1.2 --lan0-- 192.168.1.1 PREFIX-natK 10.77.K.2 ==wan0 (emulated uplink)==
//       natK 10.77.K.1 PREFIX-wan 10.77.0.1 --hosp0-- 10.77.0.2 PREFIX-hosp
//
// Every home has the same private LAN behind its own masquerading router (nftables), as real homes
// do: the hospital can reach none of them. Each home's uplink is an armtrack-wanemu link (delay,
// jitter, loss, rate, cut on demand); tcpdump can watch it in PREFIX-wan on natK.
#include "emulator.hpp"

#include <memory>
#include <string>
#include <vector>

namespace armtrack::wanemu {

struct TestbedOptions {
  std::string prefix;    ///< namespace prefix; "" = "lk" + this process's id
  int homes = 2;         ///< home namespaces, each behind its own NAT
  Shape up;              ///< home -> hospital (rate: the home's uplink)
  Shape down;            ///< hospital -> home
  std::string emulator;  ///< path of armtrack-wanemu
  std::string work_dir;  ///< its control socket and log
};

class Testbed {
 public:
  /// "" when namespaces can be made here, else why not (not root, no ip, nft or /dev/net/tun).
  static std::string unavailable();
  explicit Testbed(TestbedOptions o);
  ~Testbed();
  Testbed(const Testbed&) = delete;
  Testbed& operator=(const Testbed&) = delete;

  std::string hospital_ns() const { return o_.prefix + "-hosp"; }
  std::string wan_ns() const { return o_.prefix + "-wan"; }
  std::string nat_ns(int k) const { return o_.prefix + "-nat" + std::to_string(k); }
  std::string home_ns(int k) const { return o_.prefix + "-home" + std::to_string(k); }
  /// The interface of home k's uplink in the WAN namespace (for tcpdump).
  std::string wan_side(int k) const { return "nat" + std::to_string(k); }
  static constexpr const char* kHospitalIp = "10.77.0.2";
  /// argv run inside namespace `ns` (ip netns exec).
  std::vector<std::string> in(const std::string& ns, std::vector<std::string> argv) const;
  /// Cuts home k's uplink (both ways) or restores it.
  void cut(int k, bool on);
  /// The emulator's counters (JSON: per link, a_to_b = uplink, b_to_a = downlink).
  std::string stats();
  /// A shell command's output and exit status (for checks: ping, nft).
  static std::string shell(const std::string& cmd, int* rc = nullptr);

 private:
  void up();
  void down();
  void control(const std::string& line, std::string* reply = nullptr);
  TestbedOptions o_;
  std::string control_path_;
  int emulator_pid_ = -1;
};

}  // namespace armtrack::wanemu
