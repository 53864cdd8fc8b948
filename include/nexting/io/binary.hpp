#pragma once
// Little-endian binary encoding for checkpoints: a writer that appends numbers and arrays to a byte
// string, and a reader that takes them back with every read bounds-checked, so that a truncated or
// corrupt input is an invalid_input naming what was being read, never an out-of-bounds access.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"

namespace nexting::io {

static_assert(sizeof(double) == 8 && sizeof(float) == 4, "checkpoints assume IEEE 754 float and double");

/// FNV-1a, 64 bits: the checksum of a checkpoint's payload and the hash of a configuration text.
inline std::uint64_t fnv1a(const char* data, std::size_t size, std::uint64_t hash = 0xcbf29ce484222325ULL) noexcept {
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}
inline std::uint64_t fnv1a(const std::string& s) noexcept { return fnv1a(s.data(), s.size()); }

class byte_writer {
 public:
  template <class T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>, "byte_writer::put takes numbers");
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));  // x86 and ARM are little-endian, as the format says
    out_.append(bytes, sizeof(T));
  }
  /// A count, then the values.
  template <class T>
  void put_array(const T* data, std::size_t count) {
    put<std::uint64_t>(count);
    out_.append(reinterpret_cast<const char*>(data), count * sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put_array(v.data(), v.size());
  }
  void put_string(const std::string& s) { put_array(s.data(), s.size()); }
  /// A count, then what `write` appends to this writer: a large nested record written in place, not
  /// built apart and copied in. Reads back as get_string.
  template <class Write>
  void put_nested(Write&& write) {
    const std::size_t at = out_.size();
    put<std::uint64_t>(0);
    write(*this);
    const std::uint64_t count = out_.size() - at - sizeof(std::uint64_t);
    std::memcpy(out_.data() + at, &count, sizeof count);
  }
  const std::string& bytes() const noexcept { return out_; }
  std::string& bytes() noexcept { return out_; }

 private:
  std::string out_;
};

class byte_reader {
 public:
  /// Reads from [data, data + size); `what` names the input in error messages.
  byte_reader(const char* data, std::size_t size, std::string what) : data_(data), size_(size), what_(std::move(what)) {}
  explicit byte_reader(std::string_view bytes, std::string what) : byte_reader(bytes.data(), bytes.size(), std::move(what)) {}

  template <class T>
  T get(const char* field) {
    static_assert(std::is_arithmetic_v<T>, "byte_reader::get takes numbers");
    need(sizeof(T), field);
    T value;
    std::memcpy(&value, data_ + position_, sizeof(T));
    position_ += sizeof(T);
    return value;
  }
  /// A count, then the values; the count must match `expected` when given.
  template <class T>
  void get_array(T* out, std::size_t expected, const char* field) {
    const auto count = get<std::uint64_t>(field);
    nexting::detail::require(count == expected, what_, ": ", field, " has ", count, " values, expected ", expected);
    need(count * sizeof(T), field);
    if (count != 0) std::memcpy(out, data_ + position_, count * sizeof(T));  // an empty array may have no storage
    position_ += count * sizeof(T);
  }
  /// A count (at most `most`), then the values.
  template <class T>
  std::vector<T> get_vector(std::size_t most, const char* field) {
    std::vector<T> v(take<T>(most, field));
    if (!v.empty()) std::memcpy(v.data(), data_ + position_, v.size() * sizeof(T));
    position_ += v.size() * sizeof(T);
    return v;
  }
  /// The same as get_string, as a view into the input (no copy): valid while the input is.
  std::string_view get_view(std::size_t most, const char* field) {
    const std::size_t count = take<char>(most, field);
    const std::string_view s(data_ + position_, count);
    position_ += count;
    return s;
  }
  std::string get_string(std::size_t most, const char* field) {
    const std::size_t count = take<char>(most, field);
    std::string s(data_ + position_, count);  // one copy, straight from the input
    position_ += count;
    return s;
  }
  std::size_t remaining() const noexcept { return size_ - position_; }
  /// Throws unless every byte was read.
  void finish() const {
    nexting::detail::require(position_ == size_, what_, ": ", size_ - position_, " unexpected bytes at the end");
  }
  const std::string& what() const noexcept { return what_; }

 private:
  /// Reads a count (at most `most`) and checks that that many T follow.
  template <class T>
  std::size_t take(std::size_t most, const char* field) {
    const auto count = get<std::uint64_t>(field);
    nexting::detail::require(count <= most, what_, ": ", field, " has ", count, " values, at most ", most, " fit");
    need(count * sizeof(T), field);
    return static_cast<std::size_t>(count);
  }
  void need(std::size_t bytes, const char* field) const {
    nexting::detail::require(bytes <= size_ - position_, what_, " is truncated: ", field, " needs ", bytes, " bytes, ",
                    size_ - position_, " are left");
  }
  const char* data_;
  std::size_t size_;
  std::size_t position_ = 0;
  std::string what_;
};

}  // namespace nexting::io
