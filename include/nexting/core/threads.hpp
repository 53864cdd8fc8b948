#pragma once
// The thread policy shared by the parts of the library that split their work with OpenMP (the learner
// bank, the offline optimum): more than one thread needs a build with -fopenmp.

#include <cstddef>

#include "nexting/core/check.hpp"

namespace nexting::detail {

/// The most threads a component accepts: 256 with OpenMP (more than the cores only slows it down), 1
/// without.
inline std::size_t max_threads() {
#ifdef _OPENMP
  return 256;
#else
  return 1;
#endif
}

/// Checks a requested thread count, naming the component in the error.
inline void require_threads(std::size_t threads, const char* component) {
  require(threads >= 1 && threads <= max_threads(), component, ": threads must be in [1, ", max_threads(), "], got ",
          threads, max_threads() == 1 ? " (this build has no OpenMP)" : "");
}

}  // namespace nexting::detail
