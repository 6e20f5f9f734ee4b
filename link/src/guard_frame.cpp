// Cyclone 0.10.2's TCP framing (q_receive.c, do_packet): a 20-byte RTPS header, then an 8-byte
// SMID_ADLINK_MSG_LEN (0x81) submessage holding the whole message's length; then the rest.
#include <armtrack/link/guard.hpp>

#include <cstring>

namespace armtrack::link {

namespace {

constexpr std::size_t kHeader = 20 + 8;
constexpr std::uint8_t kMsgLen = 0x81;

std::string looks_like(const std::uint8_t* d, std::size_t n) {
  auto starts = [&](const char* s) { return n >= std::strlen(s) && std::memcmp(d, s, std::strlen(s)) == 0; };
  if (n >= 3 && d[0] == 0x16 && d[1] == 0x03) return "looks like a TLS ClientHello";
  if (starts("GET ") || starts("POST ") || starts("HEAD ") || starts("PUT ") || starts("OPTIONS "))
    return "looks like an HTTP request";
  if (starts("SSH-")) return "looks like an SSH client";
  if (starts("RTPS")) return "an RTPS message without Cyclone's TCP framing";
  return "not DDS";
}

std::uint32_t u32(const std::uint8_t* p, bool little) {
  return little ? (std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
                   std::uint32_t{p[3]} << 24)
                : (std::uint32_t{p[3]} | std::uint32_t{p[2]} << 8 | std::uint32_t{p[1]} << 16 |
                   std::uint32_t{p[0]} << 24);
}

}  // namespace

FrameCheck check_frame(const std::uint8_t* d, std::size_t n, std::size_t max_message) {
  FrameCheck c;
  // Judge as soon as a byte disagrees: a slow sender of garbage is told apart at its first bytes.
  static const std::uint8_t magic[4] = {'R', 'T', 'P', 'S'};
  for (std::size_t i = 0; i < 4 && i < n; ++i)
    if (d[i] != magic[i]) return {FrameCheck::kBad, 0, looks_like(d, n)};
  if (n > 4 && d[4] != 2)
    return {FrameCheck::kBad, 0, "RTPS version " + std::to_string(d[4]) + " (expected 2)"};
  if (n > 20 && d[20] != kMsgLen) return {FrameCheck::kBad, 0, looks_like(d, n)};
  if (n < kHeader) return c;
  const bool little = (d[21] & 1) != 0;
  const std::uint32_t next = little ? (std::uint32_t{d[22]} | std::uint32_t{d[23]} << 8)
                                    : (std::uint32_t{d[23]} | std::uint32_t{d[22]} << 8);
  if (next != 4)
    return {FrameCheck::kBad, 0, "a message-length submessage of " + std::to_string(next) + " bytes"};
  const std::uint32_t len = u32(d + 24, little);
  // Cyclone subtracts the header from the length without checking it: a length shorter than the
  // header, or longer than its buffer, never reaches it.
  if (len < kHeader || len > max_message)
    return {FrameCheck::kBad, 0, "a message length of " + std::to_string(len) + " bytes"};
  if (n < len) return c;
  return {FrameCheck::kComplete, len, {}};
}

}  // namespace armtrack::link
