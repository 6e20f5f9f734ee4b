#pragma once
// An App over a fresh index (SQLite in a temporary folder, or any location) and a store made with
// the store tests' synthetic sessions, with a clock the test moves, and a browser-like client that
// keeps cookies and the CSRF token.
#include <gtest/gtest.h>
#include <armtrack/portal/app.hpp>
#include <armtrack/portal/crypto.hpp>
#include <armtrack/portal/parse.hpp>
#include <armtrack/portal/sync.hpp>
#include <armtrack/store/session_writer.hpp>

#include <atomic>
#include <memory>
#include <regex>

#include "fixtures.hpp"

namespace armtrack::portal::testing {

namespace st = armtrack::store::testing;
inline constexpr const char* kOrigin = "https://portal.test:8443";
inline constexpr const char* kPassword = "violet tram ladder";

/// Cheap hashing for test accounts; the first sign-in rehashes with the real parameters.
inline std::string quick_hash(const std::string& pw) {
  HashParams p;
  p.t_cost = 1;
  p.m_cost_kib = 256;
  return hash_password(pw, p);
}

/// A store with `sessions` synthetic sessions (10 s, 100 Hz) per patient, one day apart.
inline void make_store(const std::filesystem::path& file, const std::vector<std::string>& patients,
                       int sessions = 1, std::int64_t t0 = st::kT0) {
  store::WriterOptions wo;
  wo.overflow = store::OverflowPolicy::kBlock;
  store::SessionWriter w(file, wo);
  int n = 0;
  for (const auto& p : patients) {
    for (int k = 0; k < sessions; ++k, ++n) {
      const std::int64_t start =
          t0 + static_cast<std::int64_t>(k) * 86400LL * 1'000'000'000LL + n * 1'000'000'000LL;
      const auto key = w.open_session(st::meta(p, "S" + std::to_string(n), start));
      for (std::uint64_t i = 0; i < 1000; ++i) {
        w.append(key, st::imu(i, start));
        w.append(key, st::arm_state(i, start));
        if (i % 4 == 0) w.append(key, st::detection(i / 4, start));
      }
      w.close_session(key, start + 1000 * st::kImuPeriod);
    }
  }
  w.flush();
}

struct Client;

class AppFixture {
 public:
  explicit AppFixture(const std::string& index_location = "",
                      std::vector<std::string> patients = {"P1", "P2"}) {
    index_ = open_index(index_location.empty() ? (dir_.path / "index.db").string() : index_location);
    make_store(dir_.path / "store.db", patients);
    store_ = std::make_unique<StoreAccess>(dir_.path / "store.db", dir_.path / "cache");
    SyncOptions so;
    so.smooth = false;  // the synthetic sessions have no real IMU data to smooth
    sync_index(*index_, *store_, so, now_);
    AppOptions o;
    o.assets = dir_.path;
    o.public_origin = kOrigin;
    o.clock = [this] { return now_.load(); };
    o.throttle.base_delay = std::chrono::milliseconds(1000);
    app_ = std::make_unique<App>(*index_, *store_, &hub_, o);
  }

  std::int64_t add_account(const std::string& name, Role role = Role::kClinician,
                           const std::vector<std::string>& patients = {}) {
    const auto id = index_->add_account({0, name, role, quick_hash(kPassword), false, now_, now_});
    for (const auto& p : patients) {
      index_->ensure_patient(p, now_);
      index_->assign(id, p);
    }
    return id;
  }

  App& app() { return *app_; }
  Index& index() { return *index_; }
  LiveHub& hub() { return hub_; }
  void advance(std::chrono::nanoseconds d) { now_ += d.count(); }
  std::int64_t now() const { return now_; }
  const std::filesystem::path& dir() const { return dir_.path; }

 private:
  store::testing::TempDir dir_;
  std::atomic<std::int64_t> now_{st::kT0 + 30LL * 86400 * 1'000'000'000LL};
  std::unique_ptr<Index> index_;
  std::unique_ptr<StoreAccess> store_;
  LiveHub hub_;
  std::unique_ptr<App> app_;
};

/// A browser: cookies, the CSRF token of the last page, and its own address.
struct Client {
  explicit Client(App& a, std::map<std::string, std::string> jar = {}) : app(a), cookies(std::move(jar)) {}
  App& app;
  std::map<std::string, std::string> cookies;
  std::string csrf;
  std::string address = "10.0.0.7";

  Response send(const std::string& method, const std::string& target, const std::string& body = "",
                Headers extra = {}) {
    Request r;
    r.method = method;
    r.target = target;
    r.remote_address = address;
    r.headers = {{"host", "portal.test:8443"}};
    std::string jar;
    for (const auto& [k, v] : cookies) jar += (jar.empty() ? "" : "; ") + k + "=" + v;
    if (!jar.empty()) r.headers.emplace_back("cookie", jar);
    if (method == "POST") {
      r.headers.emplace_back("origin", kOrigin);
      r.headers.emplace_back("content-type", "application/x-www-form-urlencoded");
    }
    for (auto& h : extra) {
      bool replaced = false;
      for (auto& [k, v] : r.headers)
        if (k == h.first) v = h.second, replaced = true;
      if (!replaced) r.headers.push_back(h);
    }
    r.body = body;
    auto res = app.handle(r);
    for (const auto& [k, v] : res.headers) {
      if (k != "Set-Cookie") continue;
      const auto eq = v.find('='), semi = v.find(';');
      const auto name = v.substr(0, eq), value = v.substr(eq + 1, semi - eq - 1);
      if (v.find("Max-Age=0") != std::string::npos)
        cookies.erase(name);
      else
        cookies[name] = value;
    }
    std::smatch m;
    if (std::regex_search(res.body, m, std::regex("name=\"csrf\" value=\"([^\"]+)\""))) csrf = m[1];
    return res;
  }
  Response get(const std::string& target) { return send("GET", target); }
  Response post(const std::string& target, const std::string& form) {
    return send("POST", target, form + "&csrf=" + csrf);
  }
  Response login(const std::string& name, const std::string& password = kPassword) {
    get("/login");
    return post("/login", "name=" + name + "&password=" + password);
  }
};

}  // namespace armtrack::portal::testing
