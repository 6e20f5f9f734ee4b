// MCAP reader (see mcap_format.hpp): a linear pass over the data section, as an importer needs it.
// Every error names the file, the byte offset and what was expected there.
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "mcap_format.hpp"

namespace armtrack::store::detail {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";

/// Reads little-endian fields from a byte range; `base` is the range's offset in the file.
class Cursor {
 public:
  Cursor(std::string_view d, std::uint64_t base, const std::string& file, const char* where)
      : d_(d), base_(base), file_(file), where_(where) {}
  template <class T>
  T le() {
    need(sizeof(T), "a field");
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string_view bytes(std::uint64_t n, const char* what) {
    need(n, what);
    const auto v = d_.substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::string str() {
    const auto n = le<std::uint32_t>();
    return std::string(bytes(n, "string bytes"));
  }
  std::map<std::string, std::string> map() {
    const auto n = le<std::uint32_t>();
    Cursor m(bytes(n, "map entries"), base_ + pos_ - n, file_, where_);
    std::map<std::string, std::string> out;
    while (!m.done()) {
      auto k = m.str();
      out[k] = m.str();
    }
    return out;
  }
  bool done() const { return pos_ >= d_.size(); }
  std::uint64_t offset() const { return base_ + pos_; }
  [[noreturn]] void fail(const std::string& expected, const std::string& found) const {
    throw StoreError(file_ + ": byte " + std::to_string(offset()) + where_ + ": expected " + expected +
                     ", found " + found + " (not a complete MCAP file?)");
  }

 private:
  void need(std::uint64_t n, const char* what) const {
    if (n > d_.size() - pos_)
      fail(std::string(what) + " of " + std::to_string(n) + " bytes",
           "only " + std::to_string(d_.size() - pos_) + " left");
  }
  std::string_view d_;
  std::uint64_t base_;
  std::size_t pos_ = 0;
  const std::string& file_;
  const char* where_;
};

// A chunk's records are held in memory whole; writers make chunks of about 1-4 MiB (ours, the MCAP
// library's default). A declared size is checked before anything is allocated for it (the fuzzer's
// chunk declaring 52 TB).
constexpr std::uint64_t kMaxChunkBytes = 256u << 20;

std::string decompress(const std::string& compression, std::string_view body, std::uint64_t size,
                       Cursor& at) {
  if (compression.empty()) {
    if (body.size() != size)
      at.fail(std::to_string(size) + " uncompressed bytes", std::to_string(body.size()));
    return std::string(body);
  }
  const bool zstd = compression == "zstd";
  if (!zstd && compression != "lz4") at.fail("compression zstd, lz4 or none", "'" + compression + "'");
  if (size > kMaxChunkBytes)
    at.fail("a chunk of at most " + std::to_string(kMaxChunkBytes >> 20) + " MiB uncompressed",
            "one of " + std::to_string(size) + " bytes");
  if (zstd) {
    const unsigned long long framed = ZSTD_getFrameContentSize(body.data(), body.size());
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != size)
      at.fail("a zstd frame of " + std::to_string(size) + " bytes",
              framed == ZSTD_CONTENTSIZE_ERROR ? "no zstd frame" : "one of " + std::to_string(framed));
  }
  std::string out(static_cast<std::size_t>(size), '\0');
  if (zstd) {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), body.data(), body.size());
    if (ZSTD_isError(n) || n != size)
      at.fail("a zstd frame of " + std::to_string(size) + " bytes",
              ZSTD_isError(n) ? ZSTD_getErrorName(n) : std::to_string(n));
  } else {
    LZ4F_dctx* ctx = nullptr;
    LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
    std::size_t dst = out.size(), src = body.size();
    const std::size_t rc = LZ4F_decompress(ctx, out.data(), &dst, body.data(), &src, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(rc) || dst != size)
      at.fail("an lz4 frame of " + std::to_string(size) + " bytes",
              LZ4F_isError(rc) ? LZ4F_getErrorName(rc) : std::to_string(dst));
  }
  return out;
}

void read_records(std::string_view d, std::uint64_t base, const std::string& file, const char* where,
                  McapContent& c, bool& data_end);

void read_chunk(Cursor& r, const std::string& file, McapContent& c) {
  r.le<std::uint64_t>();  // message start time
  r.le<std::uint64_t>();  // message end time
  const auto size = r.le<std::uint64_t>();
  const auto crc = r.le<std::uint32_t>();
  const auto compression = r.str();
  const auto n = r.le<std::uint64_t>();
  const auto records = decompress(compression, r.bytes(n, "chunk records"), size, r);
  const auto actual = ::crc32(::crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(records.data()),
                              static_cast<uInt>(records.size()));
  if (crc != 0 && crc != actual) r.fail("chunk CRC " + std::to_string(crc), std::to_string(actual));
  bool end = false;
  read_records(records, 0, file, " (inside a chunk)", c, end);
}

void read_one(std::uint8_t op, Cursor& r, const std::string& file, McapContent& c, bool& data_end) {
  switch (op) {
    case 0x01:  // Header
      c.profile = r.str();
      c.library = r.str();
      break;
    case 0x03: {  // Schema
      const auto id = r.le<std::uint16_t>();
      auto& s = c.schemas[id];
      s.name = r.str();
      s.encoding = r.str();
      s.data = r.str();
      break;
    }
    case 0x04: {  // Channel
      const auto id = r.le<std::uint16_t>();
      auto& ch = c.channels[id];
      ch.schema = r.le<std::uint16_t>();
      ch.topic = r.str();
      ch.encoding = r.str();
      ch.metadata = r.map();
      break;
    }
    case 0x06:
      read_chunk(r, file, c);
      break;
    case 0x0C: {  // Metadata
      auto name = r.str();
      c.metadata[name] = r.map();
      break;
    }
    case 0x0F:
      data_end = true;
      break;
    default:  // Message Index, Attachment, private records...: not needed for a linear read
      break;
  }
}

void read_records(std::string_view d, std::uint64_t base, const std::string& file, const char* where,
                  McapContent& c, bool& data_end) {
  Cursor r(d, base, file, where);
  while (!r.done() && !data_end) {
    const auto op = r.le<std::uint8_t>();
    const auto length = r.le<std::uint64_t>();
    const std::uint64_t at = r.offset();
    const auto content = r.bytes(length, "record content");
    if (op == 0) r.fail("a record opcode", "0");
    Cursor rec(content, at, file, where);
    if (op == 0x05) {  // Message: the rest of the record is the payload
      McapContent::Message m;
      m.channel = rec.le<std::uint16_t>();
      m.sequence = rec.le<std::uint32_t>();
      m.log_time = rec.le<std::uint64_t>();
      m.publish_time = rec.le<std::uint64_t>();
      if (!c.channels.count(m.channel))
        rec.fail("a message on a channel defined before it", "channel " + std::to_string(m.channel));
      m.data.assign(content.substr(22));
      c.messages.push_back(std::move(m));
    } else {
      read_one(op, rec, file, c, data_end);
    }
  }
}

}  // namespace

McapContent read_mcap(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw StoreError("cannot read " + file.string() + ": " + std::strerror(errno));
  const std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string name = file.string();
  if (d.size() < 16 || d.compare(0, 8, kMagic, 8) != 0)
    throw StoreError(name + ": not an MCAP file (it does not start with the MCAP magic bytes \\x89MCAP0)");
  if (d.compare(d.size() - 8, 8, kMagic, 8) != 0)
    throw StoreError(name + ": the MCAP file is truncated (no magic bytes at its end)");
  McapContent c;
  bool data_end = false;
  read_records(std::string_view(d).substr(8, d.size() - 16), 8, name, "", c, data_end);
  return c;
}

}  // namespace armtrack::store::detail
