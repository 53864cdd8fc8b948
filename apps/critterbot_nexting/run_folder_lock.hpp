#pragma once
// One process at a time owns a run folder: it holds an flock(2) on the folder itself for as long as it may
// write there. The kernel releases the lock when the process ends, however it ends (SIGKILL included), so
// a stale lock never blocks a later run, and since the lock is on the folder, no file can be deleted or
// replaced to take it away. RUN/run.lock only tells a refused process who holds the folder: the holder
// writes its PID there, atomically (a rename, so a symlink put there is replaced, never followed).

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nexting/core/check.hpp>
#include <nexting/io/files.hpp>
#include <string>

namespace critterbot_nexting {

inline const char* lock_file_name = "run.lock";

/// A folder's device and inode: the job writes its files by path, so before each save it checks that the
/// path still names the folder it opened (a folder moved or replaced while its run held it would get the
/// run's last files spliced into another run's).
struct folder_identity {
  dev_t device = 0;
  ino_t inode = 0;

  static folder_identity of(const std::filesystem::path& folder) {
    struct stat s {};
    nexting::require(::stat(folder.c_str(), &s) == 0, "cannot stat the run folder ", folder.string(), " (",
                     std::strerror(errno), ")");
    return {s.st_dev, s.st_ino};
  }
  void require_at(const std::filesystem::path& folder) const {
    struct stat s {};
    nexting::require(::stat(folder.c_str(), &s) == 0 && s.st_dev == device && s.st_ino == inode, "the run folder ",
                     folder.string(), " was moved or replaced while this run held it: nothing more is written there "
                     "(the run's row files went on in the folder that was moved)");
  }
};

class run_folder_lock {
 public:
  /// Takes the folder's lock, or throws naming the folder and the process that holds it. The folder must
  /// exist. Nothing in it is written (record_holder does that, once the folder is known to be the run's).
  explicit run_folder_lock(const std::filesystem::path& folder) {
    fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    nexting::require(fd_ >= 0, "cannot open the run folder ", folder.string(), " (", std::strerror(errno), ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      ::close(fd_);
      fd_ = -1;
      nexting::require(error != EWOULDBLOCK, folder.string(), " is in use by another run (process ",
                       holder(folder), "): one process at a time writes a run folder; nothing was changed");
      nexting::fail("cannot lock the run folder ", folder.string(), " (", std::strerror(error), ")");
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

  /// Writes this process's PID to FOLDER/run.lock, for the message of a process refused; by the holder of
  /// the folder's lock, once the folder is known to be the run's.
  static void record_holder(const std::filesystem::path& folder) {
    nexting::io::write_file_atomically((folder / lock_file_name).string(), std::to_string(::getpid()) + "\n");
  }

 private:
  /// The PID that RUN/run.lock names, or "unknown" (a holder that has not written it yet).
  static std::string holder(const std::filesystem::path& folder) {
    std::error_code error;
    const std::filesystem::path path = folder / lock_file_name;
    std::string pid;
    if (std::filesystem::is_regular_file(std::filesystem::symlink_status(path, error))) {
      std::ifstream in(path);
      std::getline(in, pid);
    }
    const bool digits = !pid.empty() && pid.size() < 12 && pid.find_first_not_of("0123456789") == std::string::npos;
    return digits ? pid + ", as " + path.string() + " says" : std::string("unknown");
  }
  int fd_ = -1;
};

}  // namespace critterbot_nexting
