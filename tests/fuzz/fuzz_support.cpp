#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <system_error>

namespace armtrack::fuzz {

void fail(std::string_view what) {
  std::fprintf(stderr, "fuzz check failed: %.*s\n", static_cast<int>(what.size()), what.data());
  std::fflush(stderr);
  std::abort();
}

namespace {
std::filesystem::path make_scratch() {
  std::string base = "/tmp";
  if (std::filesystem::is_directory("/dev/shm") && ::access("/dev/shm", W_OK) == 0)
    base = "/dev/shm";
  else if (const char* t = std::getenv("TMPDIR"); t != nullptr && *t != '\0')
    base = t;
  std::string templ = base + "/armtrack-fuzz-XXXXXX";
  if (::mkdtemp(templ.data()) == nullptr) fail("cannot create a scratch folder under " + base);
  return templ;
}
std::filesystem::path* g_scratch = nullptr;
void remove_scratch() {
  std::error_code ec;
  if (g_scratch != nullptr) std::filesystem::remove_all(*g_scratch, ec);
}
}  // namespace

const std::filesystem::path& scratch_dir() {
  if (g_scratch == nullptr) {
    g_scratch = new std::filesystem::path(make_scratch());
    std::atexit(remove_scratch);
  }
  return *g_scratch;
}

std::filesystem::path write_scratch(std::string_view name, const uint8_t* data, size_t size) {
  const auto path = scratch_dir() / std::string(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) fail("cannot write " + path.string());
  return path;
}

std::filesystem::path write_scratch(std::string_view name, std::string_view text) {
  return write_scratch(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

bool names_place(std::string_view what, std::string_view source) {
  if (what.substr(0, source.size()) != source) return false;
  what.remove_prefix(source.size());
  if (what.empty() || what[0] != ':') return false;
  size_t i = 1, digits = 0;
  while (i < what.size() && what[i] >= '0' && what[i] <= '9') ++i, ++digits;
  if (digits == 0 || i >= what.size() || what[i] != ':') return false;
  // "0" is no line: lines count from 1.
  return !(digits == 1 && what[1] == '0');
}

void require_place(std::string_view what, std::string_view source, std::string_view kind) {
  if (!names_place(what, source))
    fail(std::string(kind) + ": the error does not name the place (expected '" + std::string(source) +
         ":LINE:...'), got '" + std::string(what) + "'");
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace armtrack::fuzz
