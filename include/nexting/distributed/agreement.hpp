#pragma once
// Ranks that agree on how a piece of work went. Each rank of a communicator runs its part (its shard's
// step, or rank 0's reading and writing), then they learn together whether any part threw and, where
// one did, the message of the lowest such rank. No rank is then left waiting in a collective that a
// failed rank will never reach. Needs MPI (<mpi.h>).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1  // the C API only: Open MPI's deprecated C++ bindings warn under -Wextra
#endif
#include <mpi.h>

#include <chrono>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

namespace nexting::distributed {

/// An MPI call that failed, or work that some ranks refused and others did.
class shard_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws shard_error naming the call when an MPI call does not return MPI_SUCCESS.
inline void check_mpi(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw shard_error(std::string("MPI: ") + call + " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

/// Rank `root`'s text to every rank of comm (elsewhere `text` is replaced).
inline void broadcast_text(MPI_Comm comm, int root, std::string& text) {
  int rank = 0;
  check_mpi(MPI_Comm_rank(comm, &rank), "MPI_Comm_rank");
  int length = rank == root ? static_cast<int>(text.size()) : 0;
  check_mpi(MPI_Bcast(&length, 1, MPI_INT, root, comm), "MPI_Bcast (text length)");
  text.resize(static_cast<std::size_t>(length));
  check_mpi(MPI_Bcast(text.data(), length, MPI_CHAR, root, comm), "MPI_Bcast (text)");
}

/// How a part that every rank ran went, as every rank knows it.
struct outcome {
  int failures = 0;          ///< how many ranks threw
  int lowest = -1;           ///< the lowest of them (−1: none)
  std::string message;       ///< its what()
  std::exception_ptr mine;   ///< this rank's exception, if it threw
  explicit operator bool() const noexcept { return failures == 0; }
};

/// Runs `part` on this rank, then agrees with every rank of comm on how the parts went (one Allreduce
/// when all went well). `seconds`, where given, gathers the time spent agreeing (waiting for the others).
template <class F>
outcome run_and_agree(MPI_Comm comm, F&& part, double* seconds = nullptr) {
  outcome result;
  int failed = 0;
  try {
    part();
  } catch (const std::exception& e) {
    failed = 1;
    result.message = e.what();
    result.mine = std::current_exception();
  }
  const auto start = std::chrono::steady_clock::now();
  check_mpi(MPI_Allreduce(&failed, &result.failures, 1, MPI_INT, MPI_SUM, comm), "MPI_Allreduce (agreement)");
  if (seconds) *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.failures == 0) return result;
  int rank = 0;
  check_mpi(MPI_Comm_rank(comm, &rank), "MPI_Comm_rank");
  const int candidate = failed ? rank : std::numeric_limits<int>::max();
  check_mpi(MPI_Allreduce(&candidate, &result.lowest, 1, MPI_INT, MPI_MIN, comm), "MPI_Allreduce (failing rank)");
  broadcast_text(comm, result.lowest, result.message);
  return result;
}

}  // namespace nexting::distributed
