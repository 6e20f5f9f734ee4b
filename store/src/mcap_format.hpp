#pragma once
// Internal: the MCAP container (version 0), written and read from its specification
// (mcap.dev/spec: records of <opcode u8><length u64><content>, little-endian, strings as u32 length +
// UTF-8). Debian packages no MCAP library for C++, so this is ours; @mcap/core (npm) checks every file
// it writes in tests/node/mcap.test.mjs.
//
// The writer puts Schema and Channel records at the start of the data section, messages into
// zstd-compressed Chunks (each followed by one Message Index per channel), then Data End and a
// summary section grouped by opcode (Schema, Channel, Statistics, Metadata Index, Chunk Index) with
// Summary Offset records, and the Footer: a reader with HTTP range requests reads the footer, the
// summary, and only the chunks of the time range and channels it wants.
#include <armtrack/store/database.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace armtrack::store::detail {

using McapMap = std::vector<std::pair<std::string, std::string>>;

struct McapWriterOptions {
  std::size_t chunk_size = 1 << 20;  ///< uncompressed bytes per chunk (about; a message is never split)
  int zstd_level = 3;                ///< 0 = no compression
  std::string library;               ///< Header.library
  std::string profile;               ///< Header.profile ("" = none of the well-known ones)
};

class McapWriter {
 public:
  /// Creates (truncates) `file`; StoreError naming it when it cannot.
  McapWriter(const std::filesystem::path& file, McapWriterOptions options);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema, const std::string& topic, const std::string& encoding,
                            const McapMap& metadata);
  /// A Metadata record (outside chunks) and its index in the summary.
  void add_metadata(const std::string& name, const McapMap& entries);
  /// One message; log times need not be ordered (each chunk records its own range).
  void write(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, const std::string& data);
  /// Writes the last chunk, the summary and the footer, and closes the file. StoreError on failure.
  void finish();

 private:
  struct ChunkIndex {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0, index_length = 0, compressed = 0,
                  uncompressed = 0;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
  };
  void flush_chunk();
  void put(const std::string& bytes);
  std::string record(std::uint8_t op, const std::string& content) const;

  std::filesystem::path path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  unsigned long crc_ = 0;          // of everything written so far (Data End's data_section_crc)
  unsigned long summary_crc_ = 0;  // from the summary's start (the Footer's summary_crc)
  bool in_summary_ = false;
  std::vector<std::string> schemas_, channels_;  // their records, repeated in the summary
  std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_at_;
  std::vector<std::string> metadata_names_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::uint64_t messages_ = 0, first_ = UINT64_MAX, last_ = 0;
  // The chunk being filled.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0;
  bool finished_ = false;
};

/// What a reader found in a file (messages in file order, payloads copied out).
struct McapContent {
  struct Schema {
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t schema = 0;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  struct Message {
    std::uint16_t channel = 0;
    std::uint32_t sequence = 0;
    std::uint64_t log_time = 0, publish_time = 0;
    std::string data;
  };
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;
  std::map<std::string, std::map<std::string, std::string>> metadata;
};

/// Reads the whole data section of `file` (chunks decompressed, CRCs checked). StoreError naming the
/// file, the byte offset, what was expected and what was found. zstd, lz4 and uncompressed chunks.
McapContent read_mcap(const std::filesystem::path& file);

}  // namespace armtrack::store::detail
