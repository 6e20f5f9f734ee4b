#include <armtrack/link/compress.hpp>

#include <zstd.h>

#include <string>

namespace armtrack::link {

std::vector<std::uint8_t> compress(const std::vector<std::uint8_t>& data, int level) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(data.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), data.data(), data.size(), level);
  if (ZSTD_isError(n))
    throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> decompress(const std::uint8_t* data, std::size_t size, std::size_t raw_size) {
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw std::runtime_error("not a zstd frame");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != raw_size)
    throw std::runtime_error("zstd frame holds " + std::to_string(declared) + " bytes, expected " +
                             std::to_string(raw_size));
  std::vector<std::uint8_t> out(raw_size);
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("damaged zstd frame: ") + ZSTD_getErrorName(n));
  if (n != raw_size)
    throw std::runtime_error("zstd frame gave " + std::to_string(n) + " bytes, expected " +
                             std::to_string(raw_size));
  return out;
}

}  // namespace armtrack::link
