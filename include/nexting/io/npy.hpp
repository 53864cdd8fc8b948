#pragma once
// Writing arrays as NumPy .npy files (format version 1.0), which numpy.load reads directly. The run
// folders of the experiment use it for sensor logs, predictions and weights. No C++ library for this
// ships with Debian, and the format is a short text header followed by the raw little-endian data.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"

namespace nexting::io {

namespace detail {
template <class T>
constexpr const char* npy_descr() {
  if constexpr (std::is_same_v<T, float>) return "<f4";
  else if constexpr (std::is_same_v<T, double>) return "<f8";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "<i8";
  else if constexpr (std::is_same_v<T, std::uint64_t>) return "<u8";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "<i4";
  else if constexpr (std::is_same_v<T, std::uint8_t>) return "|u1";
  else static_assert(sizeof(T) == 0, "write_npy supports float, double, int32, int64, uint64 and uint8");
}

/// The header: magic, version 1.0, header length, then a Python dict literal padded with spaces to a
/// multiple of 64 bytes, or to exactly `total` bytes when given (so a header can be rewritten in place).
inline std::string npy_header(const char* descr, const std::vector<std::size_t>& shape, std::size_t total = 0) {
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (";
  for (std::size_t k = 0; k < shape.size(); ++k) dict += std::to_string(shape[k]) + (shape.size() == 1 ? "," : k + 1 < shape.size() ? ", " : "");
  dict += "), }";
  const std::size_t unpadded = 10 + dict.size() + 1;  // magic (6) + version (2) + length (2) + dict + '\n'
  dict.append(total > unpadded ? total - unpadded : (64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string header("\x93NUMPY\x01\x00", 8);
  header += static_cast<char>(dict.size() & 0xff);
  header += static_cast<char>((dict.size() >> 8) & 0xff);
  return header + dict;
}
}  // namespace detail

/// Writes the row-major array `data` of the given shape to path. x86 and ARM are little-endian, as the
/// header declares.
template <class T>
void write_npy(const std::string& path, const T* data, const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t extent : shape) count *= extent;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  nexting::detail::require(static_cast<bool>(out), "write_npy: cannot open '", path, "' for writing");
  const std::string header = detail::npy_header(detail::npy_descr<T>(), shape);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count * sizeof(T)));
  nexting::detail::require(static_cast<bool>(out.flush()), "write_npy: writing '", path, "' failed");
}

/// Streams the rows of a 2-D array to a .npy file, so a long run need not hold them in memory. The
/// header is rewritten with the true row count by finish() (or the destructor), so a run that stops
/// early still leaves a valid file.
template <class T>
class npy_row_writer {
 public:
  npy_row_writer() = default;
  npy_row_writer(const std::string& path, std::size_t row_width) : path_(path), width_(row_width) {
    out_.open(path, std::ios::binary | std::ios::trunc);
    nexting::detail::require(static_cast<bool>(out_), "npy_row_writer: cannot open '", path, "' for writing");
    write_header();
  }
  /// Continues a file this class wrote, keeping its first `rows` rows and dropping any after them (rows
  /// written after a checkpoint, before a crash). Throws if the file is not such a file or is shorter.
  npy_row_writer(const std::string& path, std::size_t row_width, std::size_t rows) : path_(path), width_(row_width) {
    const std::size_t keep = header_bytes + rows * row_width * sizeof(T);
    std::error_code error;
    const auto size = std::filesystem::file_size(path, error);
    nexting::detail::require(!error, "npy_row_writer: cannot continue '", path, "': ", error.message());
    nexting::detail::require(size >= keep, "npy_row_writer: '", path, "' has ", size, " bytes, fewer than the ", keep,
                             " of its first ", rows, " rows");
    {
      std::ifstream in(path, std::ios::binary);
      std::string header(header_bytes, '\0');
      in.read(header.data(), static_cast<std::streamsize>(header_bytes));
      const std::string expected_start = detail::npy_header(detail::npy_descr<T>(), {0, row_width}, header_bytes);
      const auto descr_end = expected_start.find("'shape'");
      nexting::detail::require(in && header.compare(0, descr_end, expected_start, 0, descr_end) == 0 &&
                                   header.find(", " + std::to_string(row_width) + "),") != std::string::npos,
                               "npy_row_writer: '", path, "' is not a ", detail::npy_descr<T>(), " file of width ",
                               row_width);
    }
    std::filesystem::resize_file(path, keep);
    out_.open(path, std::ios::binary | std::ios::in | std::ios::out);
    nexting::detail::require(static_cast<bool>(out_), "npy_row_writer: cannot open '", path, "' for writing");
    rows_ = rows;
    out_.seekp(0, std::ios::end);
  }
  npy_row_writer(const npy_row_writer&) = delete;
  npy_row_writer& operator=(const npy_row_writer&) = delete;
  npy_row_writer(npy_row_writer&&) = default;
  npy_row_writer& operator=(npy_row_writer&&) = default;
  ~npy_row_writer() {
    try {
      finish();
    } catch (...) {  // a destructor must not throw; finish() reports errors when called directly
    }
  }

  /// Appends one row of row_width values.
  void append(const T* row) {
    out_.write(reinterpret_cast<const char*>(row), static_cast<std::streamsize>(width_ * sizeof(T)));
    ++rows_;
  }
  std::size_t rows() const noexcept { return rows_; }

  /// Writes the rows so far through to the file (header included), e.g. before a checkpoint names them.
  void flush() {
    write_header();
    out_.flush();
    nexting::detail::require(!out_.fail(), "npy_row_writer: writing '", path_, "' failed");
  }

  /// Writes the final header and closes the file.
  void finish() {
    if (!out_.is_open()) return;
    write_header();
    out_.close();
    nexting::detail::require(!out_.fail(), "npy_row_writer: writing '", path_, "' failed");
  }

 private:
  static constexpr std::size_t header_bytes = 128;  // room for any 2-D shape
  void write_header() {
    const auto end = out_.tellp();
    out_.seekp(0);
    const std::string header = detail::npy_header(detail::npy_descr<T>(), {rows_, width_}, header_bytes);
    out_.write(header.data(), static_cast<std::streamsize>(header.size()));
    if (rows_ > 0) out_.seekp(end);
  }

  std::string path_;
  std::size_t width_ = 0, rows_ = 0;
  std::ofstream out_;
};

template <class T>
void write_npy(const std::string& path, const std::vector<T>& data, const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t extent : shape) count *= extent;
  nexting::detail::require(count == data.size(), "write_npy: shape has ", count, " elements but the data has ",
                           data.size());
  write_npy(path, data.data(), shape);
}

}  // namespace nexting::io
