#pragma once
// The specification of one eligibility trace that a group of GVFs shares. The trace does not depend on
// the cumulant, so every GVF with the same γ (or γ-function), λ and target policy can share one: the
// paper's 2160 GVFs need only 4 traces.

#include <optional>

#include "nexting/core/check.hpp"

namespace nexting {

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
