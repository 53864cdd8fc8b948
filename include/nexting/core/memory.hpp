#pragma once
// Refusing, before it is allocated, what cannot fit this machine's memory. With the kernel's overcommit
// the allocation itself succeeds, and filling it with zeros then gets the process killed, with no error
// for the caller to report.

#include <unistd.h>

#include <cstddef>
#include <new>
#include <sstream>
#include <string>
#include <utility>

namespace nexting {

/// Thrown when a structure would need more memory than the machine has: a std::bad_alloc (Python's
/// MemoryError) that says what was asked for.
class memory_error : public std::bad_alloc {
 public:
  explicit memory_error(std::string message) : message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

namespace detail {

/// The machine's physical memory in bytes, or 0 where it cannot be told.
inline std::size_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
}

/// Throws memory_error, naming `what`, if `bytes` (that will be written, not only reserved) are more than
/// the machine's physical memory.
inline void require_memory(const char* what, std::size_t bytes) {
  const std::size_t memory = physical_memory_bytes();
  if (memory == 0 || bytes <= memory) return;
  std::ostringstream message;
  message << what << " needs about " << static_cast<double>(bytes) / 1e9 << " GB, more than this machine's "
          << static_cast<double>(memory) / 1e9 << " GB of memory";
  throw memory_error(message.str());
}

}  // namespace detail
}  // namespace nexting
