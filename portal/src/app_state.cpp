// The App's state between requests: web sessions (resolve), throttling, the audit log's writer.
#include <armtrack/portal/crypto.hpp>

#include <cstdio>
#include <thread>

#include "handlers.hpp"

namespace armtrack::portal {

namespace {
constexpr std::int64_t kTouchEveryNs = 15'000'000'000;  // last_seen is written at most this often
constexpr std::size_t kUnknownNamesKept = 10000;        // throttle state of names without an account
}  // namespace

void App::audit(const std::string& user, const std::string& patient, const std::string& session,
                const std::string& action, const std::string& result, const std::string& address) {
  try {
    index_.append_audit({now_ns(), user, patient, session, action, result, address});
  } catch (const std::exception& e) {
    std::lock_guard lock(m_);
    ++audit_failures_;
    std::fprintf(stderr, "armtrack portal: could not write the audit log: %s\n", e.what());
  }
}

void App::audit_once(const std::string& key, const std::string& user, const std::string& patient,
                     const std::string& session, const std::string& action, const std::string& address) {
  const auto now = now_ns();
  const auto window =
      std::chrono::duration_cast<std::chrono::nanoseconds>(options_.audit_repeat_window).count();
  {
    std::lock_guard lock(m_);
    auto& seen = audit_seen_[key + "\n" + action];
    if (seen != 0 && now - seen < window) return;
    seen = now;
    if (audit_seen_.size() > 10000) audit_seen_.clear();
  }
  audit(user, patient, session, action, "ok", address);
}

std::optional<Principal> App::resolve(const Request& req) {
  const auto* header = req.header("cookie");
  if (!header) return std::nullopt;
  const auto cookies = parse_cookies(*header);
  const auto* token = cookies.get(kSessionCookie);
  if (!token || token->size() < 20 || token->size() > 100) return std::nullopt;
  const auto hash = sha256_hex(*token);
  auto ws = index_.web_session(hash);
  if (!ws) return std::nullopt;
  const auto now = now_ns();
  const auto idle = std::chrono::duration_cast<std::chrono::nanoseconds>(options_.idle_timeout).count();
  const auto absolute =
      std::chrono::duration_cast<std::chrono::nanoseconds>(options_.absolute_timeout).count();
  auto account = index_.account_by_id(ws->account_id);
  if (!account || account->disabled || now - ws->last_seen_ns >= idle || now - ws->created_ns >= absolute) {
    index_.delete_web_session(hash);
    return std::nullopt;
  }
  if (now - ws->last_seen_ns > kTouchEveryNs) {
    index_.touch_web_session(hash, now);
    ws->last_seen_ns = now;
  }
  return Principal{std::move(*account), std::move(*ws)};
}

bool App::still_valid(const std::string& token_hash) {
  const auto ws = index_.web_session(token_hash);
  if (!ws) return false;
  const auto now = now_ns();
  const auto idle = std::chrono::duration_cast<std::chrono::nanoseconds>(options_.idle_timeout).count();
  const auto absolute =
      std::chrono::duration_cast<std::chrono::nanoseconds>(options_.absolute_timeout).count();
  const auto account = index_.account_by_id(ws->account_id);
  return account && !account->disabled && now - ws->last_seen_ns < idle && now - ws->created_ns < absolute;
}

ThrottleState App::throttle_of(const std::optional<Account>& account, const std::string& name) {
  if (account) return throttle_from_text(index_.throttle_state(account->id));
  std::lock_guard lock(m_);
  const auto it = unknown_names_.find(name);
  return it == unknown_names_.end() ? ThrottleState{} : it->second;
}

void App::set_throttle(const std::optional<Account>& account, const std::string& name,
                       const ThrottleState& s) {
  if (account) return index_.set_throttle_state(account->id, to_text(s));
  std::lock_guard lock(m_);
  if (unknown_names_.size() >= kUnknownNamesKept) unknown_names_.clear();
  unknown_names_[name] = s;
}

bool App::verify_limited(const std::string& phc, const std::string& password) {
  {
    std::unique_lock lock(m_);
    hash_cv_.wait(lock, [&] { return hashes_running_ < options_.max_parallel_hashes; });
    ++hashes_running_;
  }
  const bool ok = verify_password(phc, password);
  {
    std::lock_guard lock(m_);
    --hashes_running_;
  }
  hash_cv_.notify_one();
  return ok;
}

}  // namespace armtrack::portal
