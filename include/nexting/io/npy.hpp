#pragma once
// Writing arrays as NumPy .npy files (format version 1.0), which numpy.load reads directly. The run
// folders of the experiment use it for sensor logs, predictions and weights. No C++ library for this
// ships with Debian, and the format is a short text header followed by the raw little-endian data.

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/io/files.hpp"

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

/// fdatasync, except that a special file (a pipe, /dev/null) has nothing to sync.
inline bool sync_data(int fd) { return ::fdatasync(fd) == 0 || errno == EINVAL; }
}  // namespace detail



/// Writes the row-major array `data` of the given shape to path, its data synced to disk. Throws naming the
/// file and the reason (strerror) at the write that fails. x86 and ARM are little-endian, as the header
/// declares.
template <class T>
void write_npy(const std::string& path, const T* data, const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t extent : shape) count *= extent;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  nexting::detail::require(fd >= 0, "write_npy: cannot open '", path, "' for writing (", std::strerror(errno), ")");
  const std::string header = detail::npy_header(detail::npy_descr<T>(), shape);
  const bool ok = write_all(fd, header.data(), header.size()) &&
                  write_all(fd, reinterpret_cast<const char*>(data), count * sizeof(T)) && detail::sync_data(fd);
  const int error = errno;
  if (::close(fd) != 0 || !ok)
    nexting::detail::fail("write_npy: writing '", path, "' failed (", std::strerror(ok ? errno : error), ")");
}

/// Streams the rows of a 2-D array to a .npy file, so a long run need not hold them in memory. The
/// header is rewritten with the true row count by flush() and finish() (or the destructor), so a run that
/// stops early still leaves a valid file. Every write is checked where it happens: a failure throws
/// naming the file, the row and the reason (strerror).
template <class T>
class npy_row_writer {
 public:
  npy_row_writer() = default;
  npy_row_writer(const std::string& path, std::size_t row_width) : path_(path), width_(row_width) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    nexting::detail::require(fd_ >= 0, "npy_row_writer: cannot open '", path, "' for writing (", std::strerror(errno),
                             ")");
    try {
      write_header();
      if (::lseek(fd_, static_cast<off_t>(header_bytes), SEEK_SET) < 0) fail("seeking in");
    } catch (...) {  // no destructor runs for a constructor that throws
      close_quietly();
      throw;
    }
  }
  /// Continues a file this class wrote, keeping its first `rows` rows and dropping any after them (rows
  /// written after a checkpoint, before a crash). Throws if the file is not such a file or is shorter.
  npy_row_writer(const std::string& path, std::size_t row_width, std::size_t rows) : path_(path), width_(row_width) {
    const std::size_t keep = header_bytes + rows * row_width * sizeof(T);
    hash_ = prefix_hash(path, row_width, rows);
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    nexting::detail::require(fd_ >= 0, "npy_row_writer: cannot open '", path, "' for writing (", std::strerror(errno),
                             ")");
    if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0) {
      const int e = errno;
      close_quietly();
      nexting::detail::fail("npy_row_writer: cannot cut '", path, "' back to ", rows, " rows (", std::strerror(e), ")");
    }
    rows_ = rows;
  }
  npy_row_writer(const npy_row_writer&) = delete;
  npy_row_writer& operator=(const npy_row_writer&) = delete;
  npy_row_writer(npy_row_writer&& other) noexcept { swap(other); }
  npy_row_writer& operator=(npy_row_writer&& other) noexcept {
    if (this != &other) {
      finish_quietly();  // the file this one was writing, as the destructor would
      swap(other);
    }
    return *this;
  }
  ~npy_row_writer() { finish_quietly(); }

  /// Appends one row of row_width values (buffered; a full buffer is written here, and checked).
  void append(const T* row) {
    const char* bytes = reinterpret_cast<const char*>(row);
    buffer_.insert(buffer_.end(), bytes, bytes + width_ * sizeof(T));
    hash_ = fnv1a(bytes, width_ * sizeof(T), hash_);
    ++rows_;
    if (buffer_.size() >= buffer_bytes) drain();
  }
  std::size_t rows() const noexcept { return rows_; }
  /// The FNV-1a of the bytes of every row so far (the header left out): what a checkpoint records, so that
  /// a resumed run can tell its own rows from another run's.
  std::uint64_t content_hash() const noexcept { return hash_; }

  /// Checks that path is a file of this class, type and width with at least `rows` rows, and returns the
  /// content_hash() of those rows. Reads, changes nothing; throws naming the file otherwise.
  static std::uint64_t prefix_hash(const std::string& path, std::size_t row_width, std::size_t rows) {
    const std::size_t keep = header_bytes + rows * row_width * sizeof(T);
    std::error_code error;
    const auto size = std::filesystem::file_size(path, error);
    nexting::detail::require(!error, "npy_row_writer: cannot continue '", path, "': ", error.message());
    nexting::detail::require(size >= keep, "npy_row_writer: '", path, "' has ", size, " bytes, fewer than the ", keep,
                             " of its first ", rows, " rows");
    std::ifstream in(path, std::ios::binary);
    std::string chunk(header_bytes, '\0');
    in.read(chunk.data(), static_cast<std::streamsize>(header_bytes));
    const std::string expected_start = detail::npy_header(detail::npy_descr<T>(), {0, row_width}, header_bytes);
    const auto descr_end = expected_start.find("'shape'");
    nexting::detail::require(in && chunk.compare(0, descr_end, expected_start, 0, descr_end) == 0 &&
                                 chunk.find(", " + std::to_string(row_width) + "),") != std::string::npos,
                             "npy_row_writer: '", path, "' is not a ", detail::npy_descr<T>(), " file of width ",
                             row_width);
    std::uint64_t hash = fnv1a(nullptr, 0);
    chunk.resize(buffer_bytes);
    for (std::size_t left = keep - header_bytes; left > 0;) {
      const std::size_t n = std::min(left, chunk.size());
      in.read(chunk.data(), static_cast<std::streamsize>(n));
      nexting::detail::require(static_cast<bool>(in), "npy_row_writer: cannot read '", path, "'");
      hash = fnv1a(chunk.data(), n, hash);
      left -= n;
    }
    return hash;
  }

  /// Writes the rows so far through to the disk (header included, synced), e.g. before a checkpoint names
  /// them.
  void flush() {
    drain();
    write_header();
    if (!detail::sync_data(fd_)) fail("syncing");
  }

  /// Writes the final header, syncs and closes the file.
  void finish() {
    if (fd_ < 0) return;
    flush();
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("closing");
  }

 private:
  static constexpr std::size_t header_bytes = 128;  // room for any 2-D shape
  static constexpr std::size_t buffer_bytes = 1 << 16;

  [[noreturn]] void fail(const char* what) const {
    nexting::detail::fail("npy_row_writer: ", what, " '", path_, "' failed at row ", rows_, " (", std::strerror(errno),
                          ")");
  }
  void drain() {
    if (!buffer_.empty() && !write_all(fd_, buffer_.data(), buffer_.size())) fail("writing");
    buffer_.clear();
  }
  void write_header() {  // with pwrite: the file position stays at the end of the rows
    const std::string header = detail::npy_header(detail::npy_descr<T>(), {rows_, width_}, header_bytes);
    if (!write_all(fd_, header.data(), header.size(), 0)) fail("writing the header of");
  }
  void finish_quietly() noexcept {
    try {
      finish();
    } catch (...) {  // a destructor must not throw; finish() reports errors when called directly
    }
    close_quietly();
  }
  void close_quietly() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void swap(npy_row_writer& other) noexcept {
    std::swap(path_, other.path_);
    std::swap(width_, other.width_);
    std::swap(rows_, other.rows_);
    std::swap(fd_, other.fd_);
    std::swap(buffer_, other.buffer_);
    std::swap(hash_, other.hash_);
  }

  std::string path_;
  std::size_t width_ = 0, rows_ = 0;
  int fd_ = -1;
  std::vector<char> buffer_;
  std::uint64_t hash_ = fnv1a(nullptr, 0);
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
