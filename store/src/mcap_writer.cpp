// MCAP writer (see mcap_format.hpp): records as the specification lays them out, zstd through
// Debian's libzstd, CRC32 through zlib.
#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>

#include "mcap_format.hpp"

namespace armtrack::store::detail {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kDataEnd = 0x0F,
  kSummaryOffset = 0x0E,
};

template <class T>
void put_le(std::string& b, T v) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));  // x86-64: little-endian as MCAP wants
  b.append(raw, sizeof(T));
}
void put_str(std::string& b, const std::string& s) {
  put_le(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}
void put_map(std::string& b, const McapMap& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    put_str(body, k);
    put_str(body, v);
  }
  put_str(b, body);  // u32 byte length + entries
}
unsigned long crc32_of(unsigned long crc, const std::string& s) {
  return ::crc32(crc, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size()));
}

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& file, McapWriterOptions options)
    : path_(file), options_(std::move(options)) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
  }
  file_ = std::fopen(file.c_str(), "wb");
  if (!file_) throw StoreError("cannot write " + file.string() + ": " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  crc_ = ::crc32(0L, Z_NULL, 0);
  put(std::string(kMagic, 8));
  std::string h;
  put_str(h, options_.profile);
  put_str(h, options_.library);
  put(record(kHeader, h));
}

McapWriter::~McapWriter() {
  if (file_) std::fclose(file_);
}

std::string McapWriter::record(std::uint8_t op, const std::string& content) const {
  std::string r;
  r.reserve(9 + content.size());
  r.push_back(static_cast<char>(op));
  put_le(r, static_cast<std::uint64_t>(content.size()));
  r += content;
  return r;
}

void McapWriter::put(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw StoreError("writing " + path_.string() + " failed: " + std::strerror(errno) + " (disk full?)");
  crc_ = crc32_of(crc_, bytes);
  if (in_summary_) summary_crc_ = crc32_of(summary_crc_, bytes);
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  std::string c;
  put_le(c, id);
  put_str(c, name);
  put_str(c, encoding);
  put_str(c, data);  // u32-prefixed bytes
  schemas_.push_back(record(kSchema, c));
  put(schemas_.back());
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema, const std::string& topic,
                                      const std::string& encoding, const McapMap& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  std::string c;
  put_le(c, id);
  put_le(c, schema);
  put_str(c, topic);
  put_str(c, encoding);
  put_map(c, metadata);
  channels_.push_back(record(kChannel, c));
  put(channels_.back());
  counts_[id] = 0;
  return id;
}

void McapWriter::add_metadata(const std::string& name, const McapMap& entries) {
  std::string c;
  put_str(c, name);
  put_map(c, entries);
  const auto r = record(kMetadata, c);
  metadata_at_.emplace_back(offset_, r.size());
  metadata_names_.push_back(name);
  put(r);
}

void McapWriter::write(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, const std::string& data) {
  chunk_index_[channel].emplace_back(log_time, chunk_.size());
  chunk_.push_back(static_cast<char>(kMessage));
  put_le(chunk_, static_cast<std::uint64_t>(2 + 4 + 8 + 8 + data.size()));
  put_le(chunk_, channel);
  put_le(chunk_, sequence);
  put_le(chunk_, log_time);
  put_le(chunk_, publish_time);
  chunk_ += data;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  first_ = std::min(first_, log_time);
  last_ = std::max(last_, log_time);
  ++messages_;
  ++counts_[channel];
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

// Chunk record, then one Message Index per channel of the chunk; their places go into the Chunk Index.
void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  std::string body;
  const char* compression = options_.zstd_level > 0 ? "zstd" : "";
  if (options_.zstd_level > 0) {
    body.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(body.data(), body.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) throw StoreError("compressing " + path_.string() + ": " + ZSTD_getErrorName(n));
    body.resize(n);
  } else {
    body = chunk_;
  }
  std::string c;
  put_le(c, chunk_start_);
  put_le(c, chunk_end_);
  put_le(c, static_cast<std::uint64_t>(chunk_.size()));
  put_le(c, static_cast<std::uint32_t>(crc32_of(::crc32(0L, Z_NULL, 0), chunk_)));
  put_str(c, compression);
  put_le(c, static_cast<std::uint64_t>(body.size()));
  c += body;
  ChunkIndex ci;
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = offset_;
  ci.compressed = body.size();
  ci.uncompressed = chunk_.size();
  const auto r = record(kChunk, c);
  ci.length = r.size();
  put(r);
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string m;
    put_le(m, channel);
    put_le(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      put_le(m, t);
      put_le(m, at);
    }
    ci.index_offsets.emplace_back(channel, offset_);
    put(record(kMessageIndex, m));
  }
  ci.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = UINT64_MAX;
  chunk_end_ = 0;
}

void McapWriter::finish() {
  if (finished_) return;
  flush_chunk();
  std::string de;
  put_le(de, static_cast<std::uint32_t>(crc_));
  put(record(kDataEnd, de));

  const std::uint64_t summary_start = offset_;
  summary_crc_ = ::crc32(0L, Z_NULL, 0);
  in_summary_ = true;
  std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](std::uint8_t op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t at = offset_;
    for (const auto& r : records) put(r);
    groups.emplace_back(op, at, offset_ - at);
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string st;
  put_le(st, messages_);
  put_le(st, static_cast<std::uint16_t>(schemas_.size()));
  put_le(st, static_cast<std::uint32_t>(channels_.size()));
  put_le(st, std::uint32_t{0});  // attachments
  put_le(st, static_cast<std::uint32_t>(metadata_at_.size()));
  put_le(st, static_cast<std::uint32_t>(chunk_indexes_.size()));
  put_le(st, messages_ ? first_ : std::uint64_t{0});
  put_le(st, messages_ ? last_ : std::uint64_t{0});
  std::string counts;
  for (const auto& [channel, n] : counts_) {
    put_le(counts, channel);
    put_le(counts, n);
  }
  put_str(st, counts);
  group(kStatistics, {record(kStatistics, st)});
  std::vector<std::string> records;
  for (std::size_t i = 0; i < metadata_at_.size(); ++i) {
    std::string m;
    put_le(m, metadata_at_[i].first);
    put_le(m, metadata_at_[i].second);
    put_str(m, metadata_names_[i]);
    records.push_back(record(kMetadataIndex, m));
  }
  group(kMetadataIndex, records);
  records.clear();
  for (const auto& ci : chunk_indexes_) {
    std::string m;
    put_le(m, ci.start);
    put_le(m, ci.end);
    put_le(m, ci.offset);
    put_le(m, ci.length);
    std::string offsets;
    for (const auto& [channel, at] : ci.index_offsets) {
      put_le(offsets, channel);
      put_le(offsets, at);
    }
    put_str(m, offsets);
    put_le(m, ci.index_length);
    put_str(m, options_.zstd_level > 0 ? "zstd" : "");
    put_le(m, ci.compressed);
    put_le(m, ci.uncompressed);
    records.push_back(record(kChunkIndex, m));
  }
  group(kChunkIndex, records);
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& [op, at, length] : groups) {
    std::string so;
    so.push_back(static_cast<char>(op));
    put_le(so, at);
    put_le(so, length);
    put(record(kSummaryOffset, so));
  }
  // Footer: the summary CRC covers the summary section through the footer's summary_offset_start.
  std::string footer_head;
  footer_head.push_back(static_cast<char>(kFooter));
  put_le(footer_head, std::uint64_t{8 + 8 + 4});
  put_le(footer_head, summary_start);
  put_le(footer_head, summary_offset_start);
  put(footer_head);
  in_summary_ = false;
  std::string tail;
  put_le(tail, static_cast<std::uint32_t>(summary_crc_));
  tail.append(kMagic, 8);
  put(tail);
  if (std::fflush(file_) != 0 || std::fclose(file_) != 0) {
    file_ = nullptr;
    throw StoreError("writing " + path_.string() + " failed: " + std::strerror(errno) + " (disk full?)");
  }
  file_ = nullptr;
  finished_ = true;
}

}  // namespace armtrack::store::detail
