#pragma once
// Shared by the session-folder harnesses: read the fuzzed bytes as FILE; a FormatError must name
// FILE:LINE:COLUMN; an accepted file is written back with the writer, read again and must give the
// same rows (compared by `same`).
#include <armtrack/io/session_folder.hpp>

#include <string>

#include "../fuzz_support.hpp"

namespace armtrack::fuzz {

template <class Read, class Write, class Same>
int io_roundtrip(const uint8_t* data, size_t size, std::string_view name, Read read, Write write, Same same) {
  const auto path = write_scratch(name, data, size);
  decltype(read(path)) rows;
  try {
    rows = read(path);
  } catch (const io::FormatError& e) {
    require_place(e.what(), path.string(), name);
    return 0;
  }
  const auto again_path = scratch_dir() / ("again-" + std::string(name));
  write(again_path, rows);
  decltype(read(path)) again;
  try {
    again = read(again_path);
  } catch (const io::FormatError& e) {
    fail(std::string(name) + ": what the writer wrote does not read back: " + e.what());
  }
  same(rows, again);
  return 0;
}

/// Rows of two vectors compared one by one with `eq(a, b)`; fail()s naming the first difference.
template <class V, class Eq>
void same_rows(const V& a, const V& b, std::string_view name, Eq eq) {
  require(a.size() == b.size(), std::string(name) + ": " + std::to_string(a.size()) + " rows read, " +
                                    std::to_string(b.size()) + " after writing them back");
  for (size_t i = 0; i < a.size(); ++i)
    require(eq(a[i], b[i]),
            std::string(name) + ": row " + std::to_string(i + 1) + " changed on writing back");
}

template <class M>
bool same_matrix(const M& a, const M& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a.data()[i], b.data()[i])) return false;
  return true;
}

}  // namespace armtrack::fuzz
