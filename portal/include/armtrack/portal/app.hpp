#pragma once
// The portal's request handling: Request -> Response, pure of sockets. One App serves every
// connection from the HTTP layer's threads (handle() is thread-safe).
//
// Every request goes through the same gate (app.cpp): parse, find the route, resolve the signed-in
// account from the session cookie, check CSRF and Origin on state-changing requests, and ask the
// one authorization function (authz.hpp) whether it may proceed; then the route's handler runs.
#include <armtrack/portal/http.hpp>
#include <armtrack/portal/index.hpp>
#include <armtrack/portal/live.hpp>
#include <armtrack/portal/password.hpp>
#include <armtrack/portal/store_access.hpp>
#include <armtrack/portal/throttle.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace armtrack::portal {

namespace detail {
struct Ctx;
struct Route;
}  // namespace detail

struct AppOptions {
  std::filesystem::path assets;                  ///< share/armtrack/portal (css, js, vendor)
  std::chrono::minutes idle_timeout{30};         ///< a web session ends after this long unused
  std::chrono::hours absolute_timeout{12};       ///< and this long after sign-in, whatever
  ThrottleOptions throttle;                      ///< login throttling per account
  int max_parallel_hashes = 2;                   ///< Argon2id evaluations at once (19 MiB each)
  std::string public_origin;                     ///< "https://host:port" to check Origin against; "" = Host
  std::chrono::seconds live_recheck{5};          ///< an event stream re-checks its sign-in this often
  std::chrono::seconds live_max_duration{3600};  ///< and ends after this long (the page reconnects)
  std::chrono::minutes audit_repeat_window{10};  ///< repeated replay/export requests: one audit row
  std::function<std::int64_t()> clock;           ///< ns since epoch; default: the system clock
};

/// The signed-in account of a request.
struct Principal {
  Account account;
  WebSession session;
};

class App {
 public:
  /// `live` may be null (no bus): the live pages then say so.
  App(Index& index, StoreAccess& store, LiveHub* live, AppOptions options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  Response handle(const Request& request);

  Index& index() { return index_; }
  StoreAccess& store() { return store_; }
  LiveHub* live() { return live_; }
  const AppOptions& options() const { return options_; }
  std::int64_t now_ns() const { return options_.clock(); }

  /// Records one audit row (never throws: a failure is printed to stderr and counted).
  void audit(const std::string& user, const std::string& patient, const std::string& session,
             const std::string& action, const std::string& result, const std::string& address);
  /// Like audit(), but once per (key, action) within audit_repeat_window (replay chunks, ranges).
  void audit_once(const std::string& key, const std::string& user, const std::string& patient,
                  const std::string& session, const std::string& action, const std::string& address);
  std::uint64_t audit_failures() const { return audit_failures_; }

  /// The web session of the request's cookie, when valid (touches it); nullopt otherwise.
  std::optional<Principal> resolve(const Request& request);
  /// Is this web session still valid now (for event streams that outlive their request)?
  bool still_valid(const std::string& token_hash);

  /// Throttle state of a login name (an account's is kept in the index, an unknown name's here).
  ThrottleState throttle_of(const std::optional<Account>& account, const std::string& name);
  void set_throttle(const std::optional<Account>& account, const std::string& name,
                    const ThrottleState& state);
  /// Argon2id verify with at most max_parallel_hashes at once.
  bool verify_limited(const std::string& phc, const std::string& password);

 private:
  Response run(detail::Ctx& c, const detail::Route& route);

  Index& index_;
  StoreAccess& store_;
  LiveHub* live_;
  AppOptions options_;
  std::mutex m_;
  std::map<std::string, ThrottleState> unknown_names_;
  std::map<std::string, std::int64_t> audit_seen_;
  std::condition_variable hash_cv_;
  int hashes_running_ = 0;
  std::uint64_t audit_failures_ = 0;
};

/// The cookie names: __Host- makes the browser refuse them unless Secure, Path=/ and host-only.
inline constexpr const char* kSessionCookie = "__Host-armtrack";
inline constexpr const char* kLoginCookie = "__Host-armtrack-login";

}  // namespace armtrack::portal
