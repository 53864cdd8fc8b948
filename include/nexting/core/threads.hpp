#pragma once
// The thread policy shared by the parts of the library that split their work with OpenMP (the learner
// bank, the offline optimum): more than one thread needs a build with -fopenmp.
//
// Two ways OpenMP can end a process, which the policy rules out:
//   - fork(): GNU libgomp's worker threads do not survive it, and a child's first parallel region waits
//     for them forever. A child forked after this process ran threads runs on one thread instead
//     (usable_threads), whatever its thread count says.
//   - a thread that cannot be created: libgomp prints "Thread creation failed" and exits. require_threads
//     starts the threads a count asks for once, as plain threads with OpenMP's stack size, and refuses the
//     count if they cannot all be had.

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#ifdef _OPENMP
#include <pthread.h>
#endif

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

/// True in a child forked after this process (or an ancestor) first ran a parallel region.
inline std::atomic<bool>& forked_after_threads() {
  static std::atomic<bool> forked{false};
  return forked;
}

/// The threads a parallel region asked to use `threads` may use now: `threads`, or 1 in a child forked
/// after threads ran. Call it before every parallel region: the first call with more than one thread
/// registers the fork handler, before OpenMP makes its workers.
inline std::size_t usable_threads(std::size_t threads) {
#ifdef _OPENMP
  if (threads <= 1) return 1;
  static const int registered = pthread_atfork(nullptr, nullptr, [] { forked_after_threads().store(true); });
  (void)registered;  // it fails only without memory; then a forked child is as without it
  return forked_after_threads().load(std::memory_order_relaxed) ? 1 : threads;
#else
  (void)threads;
  return 1;
#endif
}

#ifdef _OPENMP
/// The stack size libgomp gives its workers: OMP_STACKSIZE or GOMP_STACKSIZE (a number of kilobytes, or
/// with a suffix B, K, M or G), else 0 for the default of a new thread.
inline std::size_t openmp_stack_size() {
  for (const char* name : {"OMP_STACKSIZE", "GOMP_STACKSIZE"}) {
    const char* text = std::getenv(name);
    if (text == nullptr) continue;
    char* end = nullptr;
    const unsigned long long value = std::strtoull(text, &end, 10);
    while (*end == ' ') ++end;
    std::size_t unit = 1024;
    switch (*end) {
      case 'b': case 'B': unit = 1; break;
      case 'm': case 'M': unit = std::size_t{1} << 20; break;
      case 'g': case 'G': unit = std::size_t{1} << 30; break;
      default: break;
    }
    return static_cast<std::size_t>(value) * unit;
  }
  return 0;
}

/// Starts `count` threads with OpenMP's stack size, all alive at once, then ends them: 0 if all started,
/// else the error of the first that did not (errno's value).
inline int try_start_threads(std::size_t count) {
  pthread_attr_t attributes;
  if (int error = pthread_attr_init(&attributes)) return error;
  if (const std::size_t stack = openmp_stack_size(); stack > 0) pthread_attr_setstacksize(&attributes, stack);
  static std::mutex gate;  // held while they start, so that none ends (and frees its stack) before the last
  std::vector<pthread_t> started;
  started.reserve(count);
  int error = 0;
  {
    std::lock_guard<std::mutex> hold(gate);
    for (std::size_t k = 0; k < count && error == 0; ++k) {
      pthread_t thread;
      error = pthread_create(
          &thread, &attributes,
          [](void*) -> void* {
            std::lock_guard<std::mutex> wait(gate);
            return nullptr;
          },
          nullptr);
      if (error == 0) started.push_back(thread);
    }
  }
  for (pthread_t thread : started) pthread_join(thread, nullptr);
  pthread_attr_destroy(&attributes);
  return error;
}
#endif

/// Checks a requested thread count, naming the component in the error: in [1, max_threads()], and the
/// threads can be created now. Then OpenMP makes its workers for this calling thread, while they can be.
inline void require_threads(std::size_t threads, const char* component) {
  require(threads >= 1 && threads <= max_threads(), component, ": threads must be in [1, ", max_threads(), "], got ",
          threads, max_threads() == 1 ? " (this build has no OpenMP)" : "");
#ifdef _OPENMP
  const std::size_t usable = usable_threads(threads);
  if (usable <= 1) return;
  const int error = try_start_threads(usable - 1);  // the calling thread is the first
  require(error == 0, component, ": ", threads, " threads cannot be started now (", std::strerror(error),
          "): too little memory or too many threads for this process; ask for fewer");
#pragma omp parallel num_threads(static_cast<int>(usable))
  {
  }
#endif
}

}  // namespace nexting::detail
