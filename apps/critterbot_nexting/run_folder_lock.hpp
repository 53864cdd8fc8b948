#pragma once
// One process at a time owns a run folder: it holds an flock(2) on RUN/run.lock for as long as it may
// write there. The kernel releases the lock when the process ends, however it ends (SIGKILL included), so
// a stale lock file never blocks a later run; the file stays, since unlinking a lock file races with the
// next process that opens it.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nexting/core/check.hpp>
#include <string>

namespace critterbot_nexting {

inline const char* lock_file_name = "run.lock";

class run_folder_lock {
 public:
  /// Takes the folder's lock, or throws naming the folder and the process that holds it. The folder must
  /// exist. Nothing else in it is touched.
  explicit run_folder_lock(const std::filesystem::path& folder) {
    const std::string path = (folder / lock_file_name).string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    nexting::require(fd_ >= 0, "cannot open the lock file ", path, " (", std::strerror(errno), ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const std::string holder = read_holder();
      ::close(fd_);
      fd_ = -1;
      nexting::require(error != EWOULDBLOCK, folder.string(), " is in use by another run (process ",
                       holder.empty() ? std::string("unknown") : holder, ", which holds ", path,
                       "): one process at a time writes a run folder; nothing was changed");
      nexting::fail("cannot lock ", path, " (", std::strerror(error), ")");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";  // for the message of a process refused
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      // The lock holds without the PID; only a refused process's message loses it.
    }
  }
  run_folder_lock(run_folder_lock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  run_folder_lock(const run_folder_lock&) = delete;
  run_folder_lock& operator=(const run_folder_lock&) = delete;
  run_folder_lock& operator=(run_folder_lock&& other) noexcept {
    if (this != &other) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = other.fd_;
      other.fd_ = -1;
    }
    return *this;
  }
  ~run_folder_lock() {
    if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
  }

 private:
  std::string read_holder() const {
    char text[32] = {};
    const ssize_t got = ::pread(fd_, text, sizeof text - 1, 0);
    std::string pid(text, got > 0 ? static_cast<std::size_t>(got) : 0);
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == '\0')) pid.pop_back();
    return pid;
  }
  int fd_ = -1;
};

}  // namespace critterbot_nexting
