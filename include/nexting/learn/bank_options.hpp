#pragma once
// How a learner bank keeps its state and steps, whatever it learns by: the lazy traces' renormalisation,
// the change-following step, and the divergence check. None of it changes what is learned (in exact
// arithmetic); a learner's own hyperparameters (α, β, ...) are in its header.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "nexting/core/check.hpp"
#include "nexting/io/binary.hpp"

namespace nexting {

struct bank_options {
  /// The bank keeps each trace as a scale B_t = Π ργλ times a scaled vector, so that a step touches only
  /// the active features. When B_t would fall below this value it folds the scale back into the weights
  /// and the trace. Smaller means fewer such steps but more rounding: the rounding error grows about as
  /// 1/renormalise_below. In (0, 1), or 0 for the default of the bank's scalar type
  /// (default_renormalise_below).
  double renormalise_below = 0.0;

  /// Trace entries below this magnitude are dropped when the trace is renormalised: each would change a
  /// weight by at most α·|δ|·trace_floor. 0 keeps every entry until it underflows.
  double trace_floor = 1e-20;

  /// After every step, check that every prediction, TD error and accumulated D is finite, and throw
  /// nexting::divergence_error naming the first GVF that is not. About 3P compares a step;
  /// docs/reliability.md gives the measured cost.
  bool check_divergence = true;

  /// The change-following step (parked_columns.hpp): a step read-modify-writes the weight columns of the
  /// features that change between φ_t and φ_{t+1} instead of every active feature's. The same learning;
  /// false gives the full pass (the benchmarks keep it as the baseline).
  bool follow_changes = true;

  /// How many epochs a feature's fold of the ended epochs may wait (bank_core.hpp's fold windows): a
  /// feature that comes back in the meantime is folded by the visit that writes it anyway, which most do.
  /// 1 folds every feature's ended epoch before the next ends. In [1, 64]; each costs one P-vector.
  std::size_t fold_epochs = 8;

  /// Steps between the change-following step's rebases, each of which writes every parked column once
  /// so that the rounding of its running offset stays bounded.
  std::uint64_t rebase_every = 1000;

  /// `who` names the caller in the errors.
  void validate(const char* who) const {
    detail::require(std::isfinite(renormalise_below) && renormalise_below >= 0.0 && renormalise_below < 1.0, who,
                    ": renormalise_below must be in (0, 1), or 0 for the default, got ", renormalise_below);
    detail::require(std::isfinite(trace_floor) && trace_floor >= 0.0 && trace_floor < 1.0, who,
                    ": trace_floor must be in [0, 1), got ", trace_floor);
    detail::require(fold_epochs >= 1 && fold_epochs <= 64, who, ": fold_epochs must be in [1, 64], got ", fold_epochs);
    detail::require(rebase_every >= 1, who, ": rebase_every must be at least 1 step, got ", rebase_every);
  }

  /// What of these a saved state depends on (the lazy traces' layout), in a checkpoint's configuration.
  void write_configuration(io::byte_writer& out) const {
    out.put(renormalise_below);
    out.put(trace_floor);
    out.put<std::uint64_t>(fold_epochs);
  }
};

/// The renormalisation threshold used when bank_options::renormalise_below is 0. Measured against the
/// textbook implementation (tests/test_learner_bank.cpp): float keeps about 1e-6 relative accuracy at
/// 0.05 and 1e-4 at 1e-3; double keeps about 1e-12 at 1e-4.
template <class Scalar>
constexpr double default_renormalise_below() {
  return sizeof(Scalar) >= sizeof(double) ? 1e-4 : 0.05;
}

}  // namespace nexting
