// Fuzz target: the portal's own parsers of request text (portal/parse.hpp), fed the way a request
// reaches them. Beast parses the HTTP message itself; these are the few hand-written lines after it.
// The input is read as a small request: "METHOD TARGET" on the first line, "Name: value" header
// lines, an empty line, then the body (a form). Must hold, for any bytes:
//  - a decoded path has no empty, "." or ".." segment, and none holds '/' or NUL;
//  - forms and cookies keep at most kMaxItems pairs; decoded names and values hold no NUL, and a
//    form's names are never empty; percent-encoding a decoded value and decoding it gives it back;
//  - a satisfiable Range lies inside the body (first <= last < size), for sizes 0, 1, 1000 and 2^63;
//  - an Origin is "http(s)://HOST" in lower case with no space, CR or LF;
//  - a media type is lower case with no ';' and no blank at either end;
//  - a valid Last-Event-ID names a session of 1..64 bytes and formats back to the same text.
#include <armtrack/portal/parse.hpp>

#include <cctype>
#include <string>

#include "../fuzz_support.hpp"

using namespace armtrack;
using portal::kMaxItems;

namespace {

std::string percent_encode(std::string_view s) {
  static const char* hex = "0123456789ABCDEF";
  std::string o;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      o += static_cast<char>(c);
    } else {
      o += '%';
      o += hex[c >> 4];
      o += hex[c & 15];
    }
  }
  return o;
}

void check_pairs(const portal::Params& p, bool decoded, std::string_view what) {
  fuzz::require(p.items.size() <= kMaxItems, std::string(what) + ": more than kMaxItems pairs kept");
  for (const auto& [k, v] : p.items) {
    if (!decoded) continue;
    fuzz::require(!k.empty(), std::string(what) + ": an empty name kept");
    fuzz::require(k.find('\0') == std::string::npos && v.find('\0') == std::string::npos,
                  std::string(what) + ": a decoded NUL kept");
    const auto back = portal::percent_decode(percent_encode(v), true);
    fuzz::require(back && *back == v, std::string(what) + ": a value does not survive encoding");
  }
}

void check_target(std::string_view target) {
  const auto t = portal::split_target(target);
  if (!t) return;
  fuzz::require(!t->first.empty() && t->first.front() == '/', "split_target: a path not starting with '/'");
  fuzz::require(t->first.find('?') == std::string_view::npos, "split_target: '?' left in the path");
  if (const auto segs = portal::split_path(t->first)) {
    fuzz::require(segs->size() <= kMaxItems, "split_path: more than kMaxItems segments");
    for (const auto& s : *segs)
      fuzz::require(!s.empty() && s != "." && s != ".." && s.find('/') == std::string::npos &&
                        s.find('\0') == std::string::npos,
                    "split_path: a segment '" + s + "' that may leave its folder");
  }
  check_pairs(portal::parse_form(t->second), true, "query");
}

void check_header(std::string_view name, std::string_view value) {
  if (name == "cookie") check_pairs(portal::parse_cookies(value), false, "cookies");
  if (name == "range") {
    for (std::uint64_t size :
         {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{1000}, std::uint64_t{1} << 63}) {
      const auto r = portal::parse_range(value, size);
      if (r.status == portal::RangeStatus::kSatisfiable)
        fuzz::require(r.range.first <= r.range.last && r.range.last < size,
                      "parse_range: a range outside the body");
    }
  }
  if (name == "origin") {
    if (const auto o = portal::parse_origin(value)) {
      fuzz::require(o->rfind("https://", 0) == 0 || o->rfind("http://", 0) == 0,
                    "parse_origin: another scheme");
      for (char c : *o)
        fuzz::require(!std::isupper(static_cast<unsigned char>(c)) && c != ' ' && c != '\r' && c != '\n',
                      "parse_origin: '" + *o + "' is not a lower-case origin");
    }
  }
  if (name == "content-type") {
    const auto m = portal::media_type(value);
    fuzz::require(m.find(';') == std::string::npos, "media_type: a parameter kept");
    for (char c : m)
      fuzz::require(!std::isupper(static_cast<unsigned char>(c)), "media_type: upper case kept");
    fuzz::require(m.empty() || (m.front() != ' ' && m.back() != ' '), "media_type: blanks kept");
  }
  if (name == "last-event-id") {
    const auto c = portal::parse_event_id(value);
    if (c.valid) {
      fuzz::require(!c.session.empty() && c.session.size() <= 64, "parse_event_id: a session of bad size");
      const auto back =
          c.session + (c.track == portal::LiveTrack::kLagged ? "/l/" : "/c/") + std::to_string(c.after_seq);
      fuzz::require(portal::parse_event_id(back).after_seq == c.after_seq, "parse_event_id: no round trip");
    }
  }
}

std::string lower(std::string_view s) {
  std::string o(s);
  for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto next_line = [&text]() {
    const auto nl = text.find('\n');
    auto line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  };
  const auto request_line = next_line();
  const auto sp = request_line.find(' ');
  check_target(sp == std::string_view::npos ? request_line : request_line.substr(sp + 1));
  for (auto line = next_line(); !line.empty(); line = next_line()) {
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    auto value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
    check_header(lower(line.substr(0, colon)), value);
  }
  check_pairs(portal::parse_form(text), true, "form");
  // The raw bytes also straight into each parser, without the request's framing.
  check_target(std::string_view(reinterpret_cast<const char*>(data), size));
  for (const char* h : {"cookie", "range", "origin", "content-type", "last-event-id"})
    check_header(h, std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
