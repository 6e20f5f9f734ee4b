// Pure request parsers (see parse.hpp). Written by hand because they are the few lines between
// Beast's already-parsed header fields and the portal's types; Beast parses the message itself.
#include <armtrack/portal/parse.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>

namespace armtrack::portal {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string o(s);
  for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

/// Decimal digits only, no sign, no overflow.
std::optional<std::uint64_t> parse_u64(std::string_view s) {
  if (s.empty() || s.size() > 19) return std::nullopt;
  std::uint64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

const std::string* Params::get(std::string_view name) const {
  for (const auto& [k, v] : items)
    if (k == name) return &v;
  return nullptr;
}

std::optional<std::string> percent_decode(std::string_view text, bool plus_as_space) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex_value(text[i + 1]), lo = hex_value(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+' && plus_as_space) {
      c = ' ';
    }
    if (c == '\0') return std::nullopt;
    out += c;
  }
  return out;
}

std::optional<std::pair<std::string_view, std::string_view>> split_target(std::string_view target) {
  if (target.empty() || target.front() != '/') return std::nullopt;
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::pair{target, std::string_view{}};
  auto query = target.substr(q + 1);
  if (const auto h = query.find('#'); h != std::string_view::npos) query = query.substr(0, h);
  return std::pair{target.substr(0, q), query};
}

std::optional<std::vector<std::string>> split_path(std::string_view path) {
  std::vector<std::string> out;
  while (!path.empty()) {
    const auto slash = path.find('/');
    const auto raw = path.substr(0, slash);
    path = slash == std::string_view::npos ? std::string_view{} : path.substr(slash + 1);
    if (raw.empty()) continue;
    auto seg = percent_decode(raw, false);
    if (!seg || *seg == "." || *seg == ".." || seg->find('/') != std::string::npos) return std::nullopt;
    if (out.size() >= kMaxItems) return std::nullopt;
    out.push_back(std::move(*seg));
  }
  return out;
}

Params parse_form(std::string_view text) {
  Params p;
  while (!text.empty() && p.items.size() < kMaxItems) {
    const auto amp = text.find('&');
    const auto pair = text.substr(0, amp);
    text = amp == std::string_view::npos ? std::string_view{} : text.substr(amp + 1);
    if (pair.empty()) continue;
    const auto eq = pair.find('=');
    auto name = percent_decode(pair.substr(0, eq), true);
    auto value =
        percent_decode(eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1), true);
    if (!name || !value || name->empty()) continue;
    p.items.emplace_back(std::move(*name), std::move(*value));
  }
  return p;
}

Params parse_cookies(std::string_view header) {
  Params p;
  while (!header.empty() && p.items.size() < kMaxItems) {
    const auto semi = header.find(';');
    const auto pair = trim(header.substr(0, semi));
    header = semi == std::string_view::npos ? std::string_view{} : header.substr(semi + 1);
    const auto eq = pair.find('=');
    if (eq == std::string_view::npos || eq == 0) continue;
    auto value = trim(pair.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
      value = value.substr(1, value.size() - 2);
    p.items.emplace_back(std::string(trim(pair.substr(0, eq))), std::string(value));
  }
  return p;
}

RangeRequest parse_range(std::string_view header, std::uint64_t size) {
  RangeRequest r;
  header = trim(header);
  constexpr std::string_view kUnit = "bytes=";
  if (header.size() <= kUnit.size() || lower(header.substr(0, kUnit.size())) != kUnit) return r;
  const auto spec = trim(header.substr(kUnit.size()));
  if (spec.find(',') != std::string_view::npos) return r;  // several ranges: the whole body
  const auto dash = spec.find('-');
  if (dash == std::string_view::npos) return r;
  const auto a = trim(spec.substr(0, dash)), b = trim(spec.substr(dash + 1));
  if (a.empty()) {  // suffix: the last N bytes
    const auto n = parse_u64(b);
    if (!n) return r;
    if (*n == 0 || size == 0) return {RangeStatus::kUnsatisfiable, {}};
    r.range = {size - std::min(*n, size), size - 1};
  } else {
    const auto first = parse_u64(a);
    if (!first) return r;
    std::uint64_t last = size == 0 ? 0 : size - 1;
    if (!b.empty()) {
      const auto l = parse_u64(b);
      if (!l || *l < *first) return r;  // invalid: ignored (RFC 9110 14.2)
      last = std::min(*l, last);
    }
    if (*first >= size) return {RangeStatus::kUnsatisfiable, {}};
    r.range = {*first, last};
  }
  r.status = RangeStatus::kSatisfiable;
  return r;
}

std::optional<std::string> parse_origin(std::string_view header) {
  const auto o = lower(trim(header));
  const auto sep = o.find("://");
  if (sep == std::string::npos || sep == 0) return std::nullopt;
  const auto scheme = o.substr(0, sep);
  if (scheme != "https" && scheme != "http") return std::nullopt;
  const auto host = std::string_view(o).substr(sep + 3);
  if (host.empty() || host.size() > 255) return std::nullopt;
  for (char c : host)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':' || c == '[' ||
          c == ']'))
      return std::nullopt;
  return o;
}

std::string media_type(std::string_view header) { return lower(trim(header.substr(0, header.find(';')))); }

StreamCursor parse_event_id(std::string_view id) {
  StreamCursor c;
  const auto a = id.find('/');
  const auto b = a == std::string_view::npos ? a : id.find('/', a + 1);
  if (b == std::string_view::npos || b != a + 2 || (id[a + 1] != 'c' && id[a + 1] != 'l')) return c;
  const auto seq = parse_u64(id.substr(b + 1));
  if (!seq) return c;
  c.session = std::string(id.substr(0, a));
  c.track = id[a + 1] == 'l' ? LiveTrack::kLagged : LiveTrack::kCausal;
  c.after_seq = *seq;
  c.valid = !c.session.empty() && c.session.size() <= 64;
  return c;
}

bool safe_header_value(std::string_view value) {
  return std::none_of(value.begin(), value.end(), [](char c) { return c == '\r' || c == '\n' || c == '\0'; });
}

}  // namespace armtrack::portal
