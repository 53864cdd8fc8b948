#pragma once
// Writing the run folder's text files: checked at the write that fails, with the reason, and atomic, so
// that a file is either whole or absent (the manifest says the run is complete, so it must never be torn).

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nexting/core/check.hpp>
#include <nexting/io/npy.hpp>
#include <string>

namespace critterbot_nexting {

/// The temporary file beside path that write_file_atomically renames over it.
inline std::filesystem::path temporary_of(const std::filesystem::path& path) {
  return path.string() + ".tmp";
}

/// Writes text to path.tmp, syncs it, renames it over path and syncs the folder. Throws naming the file and
/// strerror; the temporary is removed on failure, and a previous file at path is left as it was.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::string temporary = temporary_of(path).string();
  const auto fail = [&](const char* what) {
    const int error = errno;
    ::unlink(temporary.c_str());
    nexting::fail("writing ", path.string(), ": ", what, " ", temporary, " failed (", std::strerror(error), ")");
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("creating");
  if (!nexting::io::write_all(fd, text.data(), text.size()) || ::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    errno = error;
    fail("writing");
  }
  if (::close(fd) != 0) fail("closing");
  if (std::rename(temporary.c_str(), path.string().c_str()) != 0) fail("renaming");
  // The rename itself on disk.
  const int folder = ::open(path.parent_path().empty() ? "." : path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder >= 0) {
    ::fsync(folder);
    ::close(folder);
  }
}

/// Removes the temporaries that a kill in the middle of an atomic write leaves in a run folder (only the
/// job's own names). Throws naming one that cannot be removed.
inline void remove_temporaries(const std::filesystem::path& folder) {
  for (const char* name : {"checkpoint.ckpt", "manifest.json", "summary.txt", "report.md", "run.json",
                           "analysis/summary.json", "analysis/light0_8s_curve_names.json"}) {
    const std::filesystem::path temporary = temporary_of(folder / name);
    std::error_code error;
    std::filesystem::remove(temporary, error);
    nexting::require(!error, "cannot remove the stale ", temporary.string(), " (", error.message(), ")");
  }
}

}  // namespace critterbot_nexting
