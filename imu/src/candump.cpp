#include <armtrack/imu/candump.hpp>
#include <armtrack/imu/socketcan.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace armtrack::imu {
namespace {

constexpr uint32_t kCanEffFlag = 0x80000000u;  // linux/can.h, repeated to keep this file portable
constexpr uint32_t kCanRtrFlag = 0x40000000u;
constexpr uint32_t kCanErrFlag = 0x20000000u;

int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool set_error(std::string* error, size_t col, const std::string& what) {
  if (error) *error = "column " + std::to_string(col + 1) + ": " + what;
  return false;
}

bool parse_payload(std::string_view s, size_t col, CanFrame& f, size_t max_len, std::string* error) {
  size_t n = 0;
  for (size_t i = 0; i < s.size();) {
    if (s[i] == '.') {
      ++i;
      continue;
    }
    const int hi = hexval(s[i]);
    const int lo = i + 1 < s.size() ? hexval(s[i + 1]) : -1;
    if (hi < 0 || lo < 0)
      return set_error(error, col + i,
                       "expected hex byte pairs in the payload, got '" + std::string(s.substr(i, 4)) + "'");
    if (n >= max_len)
      return set_error(error, col + i,
                       "expected at most " + std::to_string(max_len) + " payload bytes, got more");
    f.data[n++] = static_cast<uint8_t>(hi * 16 + lo);
    i += 2;
  }
  f.len = static_cast<uint8_t>(n);
  return true;
}

// One whole line (with its '\n', NUL bytes included), however long; false at the end of the file.
bool read_line(std::FILE* file, std::string& line) {
  line.clear();
  for (int c = getc_unlocked(file); c != EOF; c = getc_unlocked(file)) {
    line.push_back(static_cast<char>(c));
    if (c == '\n') break;
  }
  return !line.empty();
}

}  // namespace

std::optional<CanFrame> parse_candump_line(std::string_view line, std::string* error,
                                           std::string* interface_name) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  CanFrame f;
  size_t p = 0;
  if (line.empty() || line[0] != '(') {
    set_error(error, 0, "expected '(' starting the timestamp, got '" + std::string(line.substr(0, 8)) + "'");
    return std::nullopt;
  }
  const size_t close = line.find(')');
  if (close == std::string_view::npos) {
    set_error(error, line.size(), "expected ')' closing the timestamp");
    return std::nullopt;
  }
  {
    double t = 0;
    auto [ptr, ec] = std::from_chars(line.data() + 1, line.data() + close, t);
    // Seconds since the Unix epoch: negative or past the year 5000 is no candump stamp (and would not
    // format back).
    if (ec != std::errc() || ptr != line.data() + close || !(t >= 0.0 && t < 1e11)) {
      set_error(error, 1,
                "expected a timestamp 'SECONDS.MICROSECONDS', got '" +
                    std::string(line.substr(1, close - 1)) + "'");
      return std::nullopt;
    }
    f.t_host = t;
    f.has_timestamp = true;
  }
  p = close + 1;
  while (p < line.size() && line[p] == ' ') ++p;
  const size_t if_end = line.find(' ', p);
  if (if_end == std::string_view::npos || if_end == p) {
    set_error(error, p, "expected an interface name and a frame 'ID#DATA'");
    return std::nullopt;
  }
  // Linux interface names: 1-15 printable characters (IFNAMSIZ), no '/'.
  for (size_t i = p; i < if_end; ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if (c <= ' ' || c >= 127 || c == '/' || i - p >= 15) {
      set_error(error, i,
                "expected an interface name of 1-15 printable characters, got '" +
                    std::string(line.substr(p, std::min<size_t>(if_end - p, 20))) + "'");
      return std::nullopt;
    }
  }
  if (interface_name) *interface_name = std::string(line.substr(p, if_end - p));
  p = if_end;
  while (p < line.size() && line[p] == ' ') ++p;
  size_t frame_end = line.find(' ', p);  // newer candump appends " T" / " R" (direction)
  if (frame_end == std::string_view::npos) frame_end = line.size();
  const std::string_view fr = line.substr(p, frame_end - p);
  const size_t hash = fr.find('#');
  if (hash == std::string_view::npos || hash == 0) {
    set_error(error, p, "expected 'ID#DATA', got '" + std::string(fr.substr(0, 16)) + "'");
    return std::nullopt;
  }
  if (hash != 3 && hash != 8) {
    set_error(error, p,
              "expected a 3-digit (standard) or 8-digit (extended) hex identifier, got '" +
                  std::string(fr.substr(0, hash)) + "'");
    return std::nullopt;
  }
  uint32_t id = 0;
  for (size_t i = 0; i < hash; ++i) {
    const int v = hexval(fr[i]);
    if (v < 0) {
      set_error(error, p + i, "expected a hex identifier, got '" + std::string(fr.substr(0, hash)) + "'");
      return std::nullopt;
    }
    id = id * 16 + static_cast<uint32_t>(v);
  }
  if (hash == 8) {
    f.error = (id & kCanErrFlag) != 0;
    f.extended = !f.error;
    f.id = id & (f.error ? 0x1FFFFFFFu : 0x1FFFFFFFu);
    if (!f.error && id > 0x1FFFFFFFu) {
      set_error(error, p,
                "expected an extended identifier <= 1FFFFFFF, got '" + std::string(fr.substr(0, hash)) + "'");
      return std::nullopt;
    }
  } else {
    if (id > 0x7FF) {
      set_error(error, p,
                "expected a standard identifier <= 7FF, got '" + std::string(fr.substr(0, hash)) + "'");
      return std::nullopt;
    }
    f.id = id;
  }
  std::string_view rest = fr.substr(hash + 1);
  size_t col = p + hash + 1;
  if (!rest.empty() && rest[0] == '#') {  // CAN FD: "##<flags nibble><data>"
    f.fd = true;
    if (rest.size() < 2 || hexval(rest[1]) < 0) {
      set_error(error, col + 1, "expected a hex flags digit after '##'");
      return std::nullopt;
    }
    f.fd_flags = static_cast<uint8_t>(hexval(rest[1]));
    rest = rest.substr(2);
    col += 2;
    if (!parse_payload(rest, col, f, 64, error)) return std::nullopt;
    static constexpr int kFdLengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
    bool valid = false;
    for (int l : kFdLengths) valid = valid || l == f.len;
    if (!valid) {
      set_error(error, col,
                "expected a CAN FD length (0-8, 12, 16, 20, 24, 32, 48, 64), got " + std::to_string(f.len));
      return std::nullopt;
    }
    return f;
  }
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    f.rtr = true;
    return f;
  }
  if (!parse_payload(rest, col, f, 8, error)) return std::nullopt;
  return f;
}

std::string format_candump_line(const CanFrame& f, std::string_view interface_name) {
  char buf[256];
  const double t = f.t_host < 0 ? 0.0 : f.t_host;
  auto sec = static_cast<unsigned long long>(t);
  auto usec = static_cast<unsigned long>(std::llround((t - static_cast<double>(sec)) * 1e6));
  if (usec >= 1000000) {
    ++sec;
    usec -= 1000000;
  }
  int n = std::snprintf(buf, sizeof buf, "(%010llu.%06lu) %.*s ", sec, usec,
                        static_cast<int>(interface_name.size()), interface_name.data());
  if (f.error)
    n += std::snprintf(buf + n, sizeof buf - n, "%08X#", f.id | kCanErrFlag);
  else if (f.extended)
    n += std::snprintf(buf + n, sizeof buf - n, "%08X#", f.id);
  else
    n += std::snprintf(buf + n, sizeof buf - n, "%03X#", f.id);
  if (f.fd)
    n += std::snprintf(buf + n, sizeof buf - n, "#%X", f.fd_flags & 0xF);
  else if (f.rtr)
    n += std::snprintf(buf + n, sizeof buf - n, "R");
  for (size_t i = 0; i < f.len && !f.rtr; ++i) n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
  (void)kCanRtrFlag;
  return std::string(buf, static_cast<size_t>(n));
}

CandumpSource::CandumpSource(const std::string& path, CandumpOptions options)
    : path_(path), options_(options) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw std::runtime_error(path + ": cannot open the candump log: " + std::strerror(errno));
}

CandumpSource::~CandumpSource() {
  if (file_) std::fclose(file_);
}

ReadStatus CandumpSource::read(CanFrame& out, std::chrono::milliseconds timeout) {
  while (true) {
    const long line_start = file_ ? std::ftell(file_) : -1;
    if (!file_ || !read_line(file_, line_)) {
      health_.connected = false;
      return ReadStatus::kEnd;
    }
    ++line_no_;
    std::string_view line(line_);
    if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
    if (line.empty()) continue;
    std::string why;
    auto f = parse_candump_line(line, &why);
    if (!f) {
      ++health_.malformed;
      if (health_.warnings.size() < options_.max_warnings)
        health_.warnings.push_back(path_ + ":" + std::to_string(line_no_) + ": skipped malformed line, " +
                                   why);
      continue;
    }
    if (options_.speed > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (!started_) {
        started_ = true;
        t_log0_ = f->t_host;
        wall0_ = now;
      }
      const auto due = wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>((f->t_host - t_log0_) / options_.speed));
      if (due > now + timeout) {
        // Not due within this call: keep the frame for the next one by rewinding one line.
        std::this_thread::sleep_for(timeout);
        std::fseek(file_, line_start, SEEK_SET);
        --line_no_;
        return ReadStatus::kTimeout;
      }
      // Frames due within 2 ms go out at once: the frames of one sample then cost one wake-up, not
      // one each (the node's CPU budget at 100 Hz is 1 % of a core).
      if (due > now + std::chrono::milliseconds(2)) std::this_thread::sleep_until(due);
    }
    ++health_.frames;
    if (f->error) count_can_error(*f, health_);
    out = *f;
    return ReadStatus::kOk;
  }
}

}  // namespace armtrack::imu
