#pragma once
// The process's peak resident memory, for the benchmarks' memory counters.

#include <fstream>
#include <string>

/// VmHWM from /proc/self/status, in MiB (Linux); 0 where it cannot be read.
inline double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // the value is in kB
  return 0.0;
}
