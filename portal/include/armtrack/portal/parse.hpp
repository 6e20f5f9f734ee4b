#pragma once
// Small pure parsers over untrusted request text: targets, percent-encoding, query strings and
// forms, cookies, Range, Origin, media types, the live stream's Last-Event-ID. Each takes a
// string_view and never throws; the fuzz target tests/fuzz/targets/portal_request.cpp calls them. Limits:
// every list parser stops at kMaxItems items.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <armtrack/portal/live.hpp>

namespace armtrack::portal {

inline constexpr std::size_t kMaxItems = 256;

/// Name-value pairs in the order sent (a query string, a form, cookies).
struct Params {
  std::vector<std::pair<std::string, std::string>> items;
  /// The first value of `name`; nullptr when absent.
  const std::string* get(std::string_view name) const;
};

/// "%41+b" -> "A b" (with plus_as_space); nullopt on a bad escape or a decoded NUL byte.
std::optional<std::string> percent_decode(std::string_view text, bool plus_as_space);

/// The path and the query of a request target ("/a/b?x=1" -> "/a/b", "x=1"); nullopt unless the
/// target is origin-form (starts with '/').
std::optional<std::pair<std::string_view, std::string_view>> split_target(std::string_view target);

/// The decoded segments of a path ("/patients/P%201" -> {"patients", "P 1"}); nullopt when a
/// segment is "." or "..", holds '/' or NUL once decoded, or escapes badly. Empty segments from
/// doubled or trailing slashes are dropped.
std::optional<std::vector<std::string>> split_path(std::string_view path);

/// application/x-www-form-urlencoded (a query string or a form body). Pairs that do not decode are
/// skipped; a name without '=' has an empty value.
Params parse_form(std::string_view text);

/// A Cookie header ("a=b; c=d"). Values keep their bytes (no decoding); quotes are removed.
Params parse_cookies(std::string_view header);

/// A single byte range resolved against a body of `size` bytes.
struct ByteRange {
  std::uint64_t first = 0;
  std::uint64_t last = 0;  ///< inclusive
  std::uint64_t length() const { return last - first + 1; }
};

enum class RangeStatus {
  kNone,           ///< no usable Range: send the whole body (200); also for several ranges
  kSatisfiable,    ///< send `range` (206)
  kUnsatisfiable,  ///< 416 with Content-Range: bytes */size
};

struct RangeRequest {
  RangeStatus status = RangeStatus::kNone;
  ByteRange range;
};

/// A Range header ("bytes=0-99", "bytes=100-", "bytes=-500") against `size` (RFC 9110 14.2).
RangeRequest parse_range(std::string_view header, std::uint64_t size);

/// The scheme://host[:port] of an Origin header, lower-cased; nullopt for "null" or malformed.
std::optional<std::string> parse_origin(std::string_view header);

/// The media type of a Content-Type header without parameters, lower-cased ("text/html").
std::string media_type(std::string_view header);

/// Where a live event stream resumes: after `after_seq` of `track` of `session`.
struct StreamCursor {
  std::string session;
  LiveTrack track = LiveTrack::kCausal;
  std::uint64_t after_seq = 0;
  bool valid = false;
};

/// A Last-Event-ID "SESSION/c/SEQ" (c causal, l lagged) -> cursor; invalid for anything else.
StreamCursor parse_event_id(std::string_view id);

/// True for header names/values that may be sent back (no CR, LF or NUL).
bool safe_header_value(std::string_view value);

}  // namespace armtrack::portal
