// DBC parsing and the bit arithmetic of signals.
//
// Bit numbering (Vector's convention): bit b of the frame is bit (b % 8) of byte (b / 8), bit 0 the
// least significant. An Intel (@1) signal starts at its LSB and grows to higher bits across bytes. A
// Motorola (@0) signal starts at its MSB and grows downwards within a byte, then continues at bit 7 of
// the next byte. With the first 8 payload bytes read as one big-endian integer (byte 0 most
// significant), bit b sits at position (7 - b/8) * 8 + b%8 and a Motorola signal is a contiguous run
// ending at its MSB there; read as a little-endian integer, an Intel signal is the run starting at b.
// Both cases then cost one shift and one mask; signals beyond byte 8 (CAN FD) go bit by bit.
#include <armtrack/imu/dbc.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace armtrack::imu {
namespace {

uint64_t load_be64(std::span<const uint8_t> p) {
  uint64_t v = 0;
  for (size_t i = 0; i < 8; ++i) v = (v << 8) | (i < p.size() ? p[i] : 0u);
  return v;
}
uint64_t load_le64(std::span<const uint8_t> p) {
  uint64_t v = 0;
  for (size_t i = std::min<size_t>(p.size(), 8); i-- > 0;) v = (v << 8) | p[i];
  return v;
}
uint64_t mask_of(int length) { return length >= 64 ? ~0ull : ((1ull << length) - 1); }

/// The frame bit holding raw bit k (0 = LSB) of a signal, in Vector numbering.
int frame_bit(const DbcSignal& s, int k) {
  if (s.order == ByteOrder::kIntel) return s.start_bit + k;
  // Motorola: walk from the MSB (raw bit length-1) downwards.
  int b = s.start_bit;
  for (int i = s.length - 1; i > k; --i) b = (b % 8 == 0) ? b + 15 : b - 1;
  return b;
}

void derive(DbcSignal& s) {
  int last = 0;
  for (int k = 0; k < s.length; ++k) last = std::max(last, frame_bit(s, k) / 8);
  s.end_byte = last + 1;
  if (s.order == ByteOrder::kIntel) {
    s.lsb_bit = s.start_bit;
  } else {
    const int lsb = frame_bit(s, 0);
    s.lsb_bit = (7 - lsb / 8) * 8 + lsb % 8;  // position in the big-endian 64-bit word
  }
}

bool fits_word(const DbcSignal& s) { return s.end_byte <= 8; }

// ---- a tiny cursor-based tokenizer for one line, with columns for error messages
struct Cursor {
  std::string_view line;
  size_t pos = 0;
  const std::string& source;
  int line_no;

  [[noreturn]] void fail(const std::string& expected) const {
    std::ostringstream msg;
    msg << source << ':' << line_no << ':' << pos + 1 << ": expected " << expected << ", got ";
    if (pos < line.size())
      msg << '\'' << line.substr(pos, 16) << '\'';
    else
      msg << "end of line";
    throw DbcError(msg.str());
  }
  void skip_ws() {
    while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
  }
  void expect(char c) {
    skip_ws();
    if (pos >= line.size() || line[pos] != c) fail(std::string{'\'', c, '\''});
    ++pos;
  }
  std::string_view word() {
    skip_ws();
    const size_t b = pos;
    while (pos < line.size() && (std::isalnum(static_cast<unsigned char>(line[pos])) || line[pos] == '_'))
      ++pos;
    if (pos == b) fail("an identifier");
    return line.substr(b, pos - b);
  }
  template <class T>
  T number(const char* what) {
    skip_ws();
    T v{};
    const char* b = line.data() + pos;
    auto [p, ec] = std::from_chars(b, line.data() + line.size(), v);
    if (ec != std::errc() || p == b) fail(what);
    pos += static_cast<size_t>(p - b);
    return v;
  }
  std::string quoted() {
    expect('"');
    const size_t b = pos;
    while (pos < line.size() && line[pos] != '"') ++pos;
    if (pos >= line.size()) fail("closing '\"'");
    return std::string(line.substr(b, pos++ - b));
  }
};

DbcSignal parse_signal(Cursor& c) {
  DbcSignal s;
  s.name = std::string(c.word());
  c.skip_ws();
  if (c.pos < c.line.size() && c.line[c.pos] != ':') c.word();  // multiplexer indicator (M / mN)
  c.expect(':');
  s.start_bit = c.number<int>("start bit");
  c.expect('|');
  s.length = c.number<int>("signal length");
  c.expect('@');
  const int order = c.number<int>("byte order 0 (Motorola) or 1 (Intel)");
  if (order != 0 && order != 1) c.fail("byte order 0 or 1");
  s.order = order == 0 ? ByteOrder::kMotorola : ByteOrder::kIntel;
  c.skip_ws();
  if (c.pos >= c.line.size() || (c.line[c.pos] != '+' && c.line[c.pos] != '-')) c.fail("sign '+' or '-'");
  s.is_signed = c.line[c.pos++] == '-';
  c.expect('(');
  s.scale = c.number<double>("scale");
  c.expect(',');
  s.offset = c.number<double>("offset");
  c.expect(')');
  c.expect('[');
  s.minimum = c.number<double>("minimum");
  c.expect('|');
  s.maximum = c.number<double>("maximum");
  c.expect(']');
  s.unit = c.quoted();
  if (s.length < 1 || s.length > 64) c.fail("a signal length of 1..64 bits");
  if (s.start_bit < 0 || s.start_bit >= 512) c.fail("a start bit of 0..511");
  if (s.scale == 0.0) c.fail("a non-zero scale");
  derive(s);
  if (s.end_byte > 64) c.fail("a signal inside 64 bytes");
  return s;
}

}  // namespace

const DbcSignal* DbcMessage::find(std::string_view signal_name) const {
  for (const auto& s : signals)
    if (s.name == signal_name) return &s;
  return nullptr;
}
const DbcMessage* Dbc::find(std::string_view message_name) const {
  for (const auto& m : messages)
    if (m.name == message_name) return &m;
  return nullptr;
}
const DbcMessage* Dbc::find(uint32_t id, bool extended) const {
  for (const auto& m : messages)
    if (m.id == id && m.extended == extended) return &m;
  return nullptr;
}

Dbc parse_dbc(std::string_view text, const std::string& source) {
  Dbc dbc;
  DbcMessage* current = nullptr;
  int line_no = 0;
  size_t b = 0;
  while (b <= text.size()) {
    size_t e = text.find('\n', b);
    if (e == std::string_view::npos) e = text.size();
    ++line_no;
    Cursor c{text.substr(b, e - b), 0, source, line_no};
    b = e + 1;
    c.skip_ws();
    const std::string_view rest = c.line.substr(c.pos);
    if (rest.starts_with("BO_ ")) {
      c.pos += 3;
      const auto raw_id = c.number<uint64_t>("message identifier");
      DbcMessage m;
      m.extended = (raw_id & 0x80000000ull) != 0;
      m.id = static_cast<uint32_t>(raw_id & 0x1FFFFFFFull);
      m.name = std::string(c.word());
      c.expect(':');
      m.dlc = c.number<int>("message length");
      if (m.dlc < 0 || m.dlc > 64) c.fail("a message length of 0..64 bytes");
      // Vector's pseudo-message for unassigned signals (id 0xC0000000): keep its signals away.
      const bool pseudo = raw_id == 0xC0000000ull;
      dbc.messages.push_back(std::move(m));
      current = pseudo ? nullptr : &dbc.messages.back();
      if (pseudo) dbc.messages.pop_back();
    } else if (rest.starts_with("SG_ ")) {
      c.pos += 3;
      DbcSignal s = parse_signal(c);
      if (current) current->signals.push_back(std::move(s));
    } else if (!rest.empty()) {
      current = rest.starts_with("SG_") ? current : nullptr;
    }
    if (e == text.size()) break;
  }
  return dbc;
}

Dbc load_dbc(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DbcError(path + ":0:0: expected a readable DBC file, got " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_dbc(ss.str(), path);
}

int64_t decode_raw(const DbcSignal& s, std::span<const uint8_t> payload) {
  uint64_t v = 0;
  if (fits_word(s)) {
    const uint64_t w = s.order == ByteOrder::kIntel ? load_le64(payload) : load_be64(payload);
    v = (w >> s.lsb_bit) & mask_of(s.length);
  } else {
    for (int k = s.length - 1; k >= 0; --k) {
      const int fb = frame_bit(s, k);
      v = (v << 1) | ((payload[static_cast<size_t>(fb / 8)] >> (fb % 8)) & 1u);
    }
  }
  if (s.is_signed && s.length < 64 && (v >> (s.length - 1)) & 1u) v |= ~mask_of(s.length);
  return static_cast<int64_t>(v);
}

void encode_raw(const DbcSignal& s, int64_t raw, std::span<uint8_t> payload) {
  const uint64_t v = static_cast<uint64_t>(raw) & mask_of(s.length);
  for (int k = 0; k < s.length; ++k) {
    const int fb = frame_bit(s, k);
    auto& byte = payload[static_cast<size_t>(fb / 8)];
    const auto bit = static_cast<uint8_t>(1u << (fb % 8));
    byte = static_cast<uint8_t>(((v >> k) & 1u) ? (byte | bit) : (byte & ~bit));
  }
}

int64_t physical_to_raw(const DbcSignal& s, double value, bool* clamped) {
  const double r = std::nearbyint((value - s.offset) / s.scale);
  // The range is checked against powers of two (exact doubles) and the result clamped as an integer:
  // 2^bits - 1 and 2^(bits-1) - 1 have no exact double beyond 53 bits, and a cast of a double past
  // the integer's range is undefined.
  const int bits = s.length;
  bool clip = std::isnan(r);
  int64_t out = 0;
  if (clip) {
    out = 0;
  } else if (s.is_signed) {
    const double edge = std::ldexp(1.0, bits - 1);
    const int64_t hi = bits >= 64 ? INT64_MAX : (int64_t{1} << (bits - 1)) - 1;
    if (r >= edge)
      out = hi, clip = true;
    else if (r < -edge)
      out = -hi - 1, clip = true;
    else
      out = static_cast<int64_t>(r);
  } else {
    const double edge = std::ldexp(1.0, bits);
    const uint64_t hi = bits >= 64 ? UINT64_MAX : (uint64_t{1} << bits) - 1;
    if (r >= edge)
      out = static_cast<int64_t>(hi), clip = true;
    else if (r < 0)
      out = 0, clip = true;
    else
      out = static_cast<int64_t>(static_cast<uint64_t>(r));  // an unsigned raw above INT64_MAX as its bits
  }
  if (clamped) *clamped = clip;
  return out;
}

}  // namespace armtrack::imu
