#pragma once
// Linear TD(λ) with accumulating traces (the paper's equations 3 and 4, with section 6's
// state-dependent γ):
//
//   δ_t     = r_{t+1} + γ_{t+1} φ_{t+1}ᵀθ_t − φ_tᵀθ_t
//   e_t     = γ_t λ e_{t−1} + φ_t,        e_{−1} = 0
//   θ_{t+1} = θ_t + α δ_t e_t
//
// This header holds the learner's hyperparameters (td_lambda) and the specification of one shared
// eligibility trace (trace_group). The trace does not depend on the cumulant, so every GVF with the
// same γ (or γ-function) and λ can share one: the paper's 2160 GVFs need only 4 traces.

#include <cmath>
#include <optional>

#include "nexting/core/check.hpp"

namespace nexting {

/// Hyperparameters of TD(λ), shared by every GVF of a learner bank.
struct td_lambda {
  /// α > 0, the step size. The paper uses 0.1 / (number of active features).
  double alpha = 0.1;

  /// The bank keeps each trace as a scale B_t = Π γλ times a scaled vector, so that a step touches only
  /// the active features (see learner_bank). When B_t would fall below this value it folds the scale
  /// back into the weights and the trace. Smaller means fewer such steps but more rounding: the
  /// rounding error grows about as 1/renormalise_below. In (0, 1), or 0 for the default of the bank's
  /// scalar type (default_renormalise_below).
  double renormalise_below = 0.0;

  /// Trace entries below this magnitude are dropped when the trace is renormalised: each would change a
  /// weight by at most α·|δ|·trace_floor. 0 keeps every entry until it underflows.
  double trace_floor = 1e-20;

  /// After every step, check that every prediction, TD error and accumulated D is finite, and throw
  /// nexting::divergence_error naming the first GVF that is not (see learner_bank). About 3P compares
  /// a step; docs/reliability.md gives the measured cost.
  bool check_divergence = true;

  void validate() const {
    detail::require(std::isfinite(alpha) && alpha > 0.0, "td_lambda: alpha must be finite and > 0, got ", alpha);
    detail::require(std::isfinite(renormalise_below) && renormalise_below >= 0.0 && renormalise_below < 1.0,
                    "td_lambda: renormalise_below must be in (0, 1), or 0 for the default, got ", renormalise_below);
    detail::require(std::isfinite(trace_floor) && trace_floor >= 0.0 && trace_floor < 1.0,
                    "td_lambda: trace_floor must be in [0, 1), got ", trace_floor);
  }
};

/// The renormalisation threshold used when td_lambda::renormalise_below is 0. Measured against the
/// textbook implementation (tests/test_learner_bank.cpp): float keeps about 1e-6 relative accuracy at
/// 0.05 and 1e-4 at 1e-3; double keeps about 1e-12 at 1e-4.
template <class Scalar>
constexpr double default_renormalise_below() {
  return sizeof(Scalar) >= sizeof(double) ? 1e-4 : 0.05;
}

/// One eligibility trace shared by the GVFs that have the same λ and the same γ (a constant, or one
/// state-dependent γ-function whose values γ_{t+1} are passed to every step).
struct trace_group {
  double lambda = 0.0;
  /// The constant γ, or empty for a state-dependent γ.
  std::optional<double> constant_gamma;

  static trace_group constant(double gamma, double lambda) { return {lambda, gamma}; }
  static trace_group state_dependent(double lambda) { return {lambda, std::nullopt}; }

  void validate() const {
    detail::require_unit_interval(lambda, "trace_group: lambda");
    if (constant_gamma) detail::require_unit_interval(*constant_gamma, "trace_group: gamma");
  }

  friend bool operator==(const trace_group& a, const trace_group& b) {
    return a.lambda == b.lambda && a.constant_gamma == b.constant_gamma;
  }
};

}  // namespace nexting
