#pragma once
// Internal: OMG CDR (XCDR1, little-endian, the DDS wire format of armtrack's @final types) for the
// MCAP export's messages. Hand-written because the store links no DDS (Cyclone's serializer lives
// behind its C API); it covers only what idl/armtrack.idl uses: primitives aligned to their size,
// bounded strings (uint32 length with the NUL, then the bytes and the NUL), enums as int32, fixed
// arrays, nested structs. A payload starts with the 4-byte encapsulation header {0, 1, 0, 0}
// (CDR_LE); alignment counts from after it.
//
// One field list per type serves both directions: visit(io, record) with io a CdrOut (writes the
// record) or a CdrIn (fills it). Fields the store does not hold go through io.fixed(value): written
// as that value, skipped when read.
#include <armtrack/store/database.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace armtrack::store::detail {

class CdrOut {
 public:
  CdrOut() { buf_.assign("\x00\x01\x00\x00", 4); }
  void clear() { buf_.resize(4); }
  const std::string& bytes() const { return buf_; }

  template <class T>
  void num(T v) {
    static_assert(std::is_arithmetic_v<T>);
    align(sizeof(T));
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // x86-64 is little-endian: CDR_LE as is
    buf_.append(raw, sizeof(T));
  }
  void u32(std::uint32_t v) { num(v); }
  void i32(std::int32_t v) { num(v); }
  void u64(std::uint64_t v) { num(v); }
  void i64(std::int64_t v) { num(v); }
  void f64(double v) { num(v); }
  void boolean(bool v) { buf_.push_back(v ? '\1' : '\0'); }
  template <class E>
  void enumeration(E v) {
    num(static_cast<std::int32_t>(v));
  }
  void str(const std::string& s) {
    num(static_cast<std::uint32_t>(s.size() + 1));
    buf_.append(s);
    buf_.push_back('\0');
  }
  template <class T>
  void fixed(T v) {
    if constexpr (std::is_same_v<T, bool>)
      boolean(v);
    else
      num(v);
  }
  void fixed_str(const std::string& s) { str(s); }

 private:
  void align(std::size_t n) { buf_.resize(4 + (buf_.size() - 4 + n - 1) / n * n, '\0'); }
  std::string buf_;
};

class CdrIn {
 public:
  /// `what` names the message in errors ("FILE: message 12 on armtrack/imu").
  CdrIn(std::string_view data, std::string what) : d_(data), what_(std::move(what)) {
    if (d_.size() < 4 || d_[0] != '\0' || (d_[1] != '\1' && d_[1] != '\0'))
      fail("a CDR encapsulation header (00 01 00 00, little-endian)");
    little_ = d_[1] == '\1';
    if (!little_) fail("little-endian CDR (big-endian is not read)");
    pos_ = 4;
  }

  template <class T>
  void num(T& v) {
    align(sizeof(T));
    need(sizeof(T));
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
  }
  void u32(std::uint32_t& v) { num(v); }
  void i32(std::int32_t& v) { num(v); }
  void u64(std::uint64_t& v) { num(v); }
  void i64(std::int64_t& v) { num(v); }
  void f64(double& v) { num(v); }
  void boolean(bool& v) {
    need(1);
    v = d_[pos_++] != '\0';
  }
  template <class E>
  void enumeration(E& v) {
    std::int32_t x = 0;
    num(x);
    v = static_cast<E>(x);
  }
  void str(std::string& s) {
    std::uint32_t n = 0;
    num(n);
    if (n == 0) fail("a string length of at least 1 (the NUL)");
    need(n);
    s.assign(d_.data() + pos_, n - 1);
    pos_ += n;
  }
  template <class T>
  void fixed(T) {
    T skip{};
    if constexpr (std::is_same_v<T, bool>)
      boolean(skip);
    else
      num(skip);
  }
  void fixed_str(const std::string&) {
    std::string skip;
    str(skip);
  }

 private:
  void align(std::size_t n) { pos_ = 4 + (pos_ - 4 + n - 1) / n * n; }
  void need(std::size_t n) {
    if (pos_ + n > d_.size())
      fail(std::to_string(n) + " more bytes at offset " + std::to_string(pos_) + " (the message has " +
           std::to_string(d_.size()) + ")");
  }
  [[noreturn]] void fail(const std::string& expected) const {
    throw StoreError(what_ + ": expected " + expected);
  }
  std::string_view d_;
  std::string what_;
  std::size_t pos_ = 0;
  bool little_ = true;
};

}  // namespace armtrack::store::detail
