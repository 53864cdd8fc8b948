#pragma once
// Checked file writes: every byte written or an error naming the file and the reason (strerror), and a
// whole-file write that is atomic, so that a file is either whole or as it was, whatever kills the
// process. The .npy writers, the checkpoints and the main job's text files all write through these.

#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <functional>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/io/binary.hpp"

namespace nexting::io {

/// Writes all `size` bytes at `offset`, or at the file position when offset < 0; false with errno set
/// on a failure (a full disk, a file-size limit, an I/O error). Retries a write cut short by a signal.
inline bool write_all(int fd, const char* data, std::size_t size, off_t offset = -1) {
  while (size > 0) {
    const ssize_t n = offset < 0 ? ::write(fd, data, size) : ::pwrite(fd, data, size, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
    if (offset >= 0) offset += n;
  }
  return true;
}

/// The temporary beside path that write_file_atomically renames over it (a kill can leave it behind).
inline std::string temporary_of(const std::string& path) { return path + ".tmp"; }

/// Writes bytes to path.tmp, syncs it, renames it over path and syncs the folder, so that the rename is
/// on disk too. Throws invalid_input naming the file, the step that failed and strerror; the temporary
/// is removed then, and a previous file at path is left as it was.
/// The same for a file given as pieces, written one after another (a large file need not be joined first).
inline void write_file_atomically(const std::string& path, const std::vector<std::string_view>& pieces) {
  const std::string temporary = temporary_of(path);
  const auto fail = [&](const char* what) {
    const int error = errno;
    ::unlink(temporary.c_str());
    nexting::detail::fail("writing ", path, ": ", what, " ", temporary, " failed (", std::strerror(error), ")");
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("creating");
  bool written = true;
  for (const std::string_view& piece : pieces) written = written && write_all(fd, piece.data(), piece.size());
  if (!written || ::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    errno = error;
    fail("writing");
  }
  if (::close(fd) != 0) fail("closing");
  if (std::rename(temporary.c_str(), path.c_str()) != 0) fail("renaming");
  const auto slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  const int folder_fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder_fd >= 0) {
    ::fsync(folder_fd);
    ::close(folder_fd);
  }
}

inline void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_file_atomically(path, std::vector<std::string_view>{bytes});
}

/// A file read once, from one open, as a stream buffer (so a pipe or FIFO, which cannot be read again,
/// works as a regular file does), with the FNV-1a of the bytes read so far: read to its end, that is the
/// file's hash, with no second read. A signal that interrupts the blocking open or a read (a FIFO waits for
/// its writer) ends it when stop_requested() says so: invalid_input naming the file. Errors name the file
/// and strerror (a folder is a read error).
class read_once_buffer : public std::streambuf {
 public:
  /// kind names the file in the error of an open that fails ("cannot open crtrlog file 'PATH' (...)").
  read_once_buffer(const std::string& path, std::function<bool()> stop_requested, const char* kind = "file")
      : path_(path), stop_requested_(std::move(stop_requested)) {
    while ((fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC)) < 0 && errno == EINTR) stop_if_asked();
    if (fd_ < 0) nexting::detail::fail("cannot open ", kind, " '", path, "' (", std::strerror(errno), ")");
  }
  read_once_buffer(const read_once_buffer&) = delete;
  read_once_buffer& operator=(const read_once_buffer&) = delete;
  ~read_once_buffer() override { ::close(fd_); }

  /// FNV-1a of every byte read so far (all of them, once the stream has reached its end).
  std::uint64_t fnv1a() const { return hash_; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    for (;;) {
      const ssize_t n = ::read(fd_, chunk_, sizeof chunk_);
      if (n > 0) {
        hash_ = nexting::io::fnv1a(chunk_, static_cast<std::size_t>(n), hash_);
        setg(chunk_, chunk_, chunk_ + n);
        return traits_type::to_int_type(*gptr());
      }
      if (n == 0) return traits_type::eof();
      if (errno != EINTR) nexting::detail::fail(path_, ": read error (", std::strerror(errno), ")");
      stop_if_asked();
    }
  }

 private:
  void stop_if_asked() const {
    if (stop_requested_ && stop_requested_())
      nexting::detail::fail(path_, ": the run was stopped by a signal while it waited for the file");
  }
  std::string path_;
  std::function<bool()> stop_requested_;
  int fd_ = -1;
  std::uint64_t hash_ = nexting::io::fnv1a(nullptr, 0);
  char chunk_[1 << 16];
};

}  // namespace nexting::io
