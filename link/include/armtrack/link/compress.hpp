#pragma once
// zstd for the link's row batches: rows of doubles and counters shrink to about half, which is what
// lets a 30-minute session's backfill fit a 2 Mbit/s uplink in 10 minutes (README, "Bandwidth").
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace armtrack::link {

/// Compresses `data` (zstd, `level` 1..19).
std::vector<std::uint8_t> compress(const std::vector<std::uint8_t>& data, int level = 3);
/// Decompresses a zstd frame of `size` bytes whose content is `raw_size` bytes. Throws
/// std::runtime_error when it is not a zstd frame, is damaged or holds another size.
std::vector<std::uint8_t> decompress(const std::uint8_t* data, std::size_t size, std::size_t raw_size);

}  // namespace armtrack::link
