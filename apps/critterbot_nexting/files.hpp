#pragma once
// Writing the run folder's text files: checked at the write that fails, with the reason, and atomic, so
// that a file is either whole or absent (the manifest says the run is complete, so it must never be torn).

#include <filesystem>
#include <nexting/core/check.hpp>
#include <nexting/io/files.hpp>
#include <string>

namespace critterbot_nexting {

/// The run folder's files are written with nexting::io::write_file_atomically (whole or absent).
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  nexting::io::write_file_atomically(path.string(), text);
}

/// Removes the temporaries that a kill in the middle of an atomic write leaves in a run folder (only the
/// job's own names). Throws naming one that cannot be removed.
inline void remove_temporaries(const std::filesystem::path& folder) {
  for (const char* name : {"checkpoint.ckpt", "manifest.json", "summary.txt", "report.md", "run.json",
                           "analysis/summary.json", "analysis/light0_8s_curve_names.json", "run.lock"}) {
    const std::filesystem::path temporary = nexting::io::temporary_of((folder / name).string());
    std::error_code error;
    if (!std::filesystem::exists(std::filesystem::symlink_status(temporary, error))) continue;  // a read-only folder too
    std::filesystem::remove(temporary, error);
    nexting::require(!error, "cannot remove the stale ", temporary.string(), " (", error.message(), ")");
  }
}

}  // namespace critterbot_nexting
