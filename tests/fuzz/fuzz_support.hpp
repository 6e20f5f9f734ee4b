#pragma once
// What every fuzz harness shares: a hard check that aborts (libFuzzer reports an abort as a crash and
// keeps the input; the replay test fails on it), a scratch folder for the parsers that read files,
// and the test that an error message names the place ("FILE:LINE:COLUMN: ..." or "FILE:LINE: ...").
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace armtrack::fuzz {

/// Prints "fuzz check failed: WHAT" and aborts.
[[noreturn]] void fail(std::string_view what);
inline void require(bool ok, std::string_view what) {
  if (!ok) fail(what);
}

/// The process's own scratch folder (under /dev/shm when it exists, else TMPDIR or /tmp), removed
/// at exit.
const std::filesystem::path& scratch_dir();
/// Writes `size` bytes to scratch_dir()/name (replacing it) and returns its path.
std::filesystem::path write_scratch(std::string_view name, const uint8_t* data, size_t size);
std::filesystem::path write_scratch(std::string_view name, std::string_view text);

/// True when `what` starts with "SOURCE:LINE:" (LINE a positive number), optionally ":COLUMN:".
bool names_place(std::string_view what, std::string_view source);
/// fail()s unless names_place(); `kind` names the parser in the message.
void require_place(std::string_view what, std::string_view source, std::string_view kind);

/// Equal doubles, bit for bit (NaN equals NaN of the same bits; -0 differs from +0 only in sign).
bool same_bits(double a, double b);

}  // namespace armtrack::fuzz
