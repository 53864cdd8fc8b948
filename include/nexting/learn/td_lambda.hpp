#pragma once
// Linear TD(λ) with accumulating traces (the paper's equations 3 and 4, with section 6's
// state-dependent γ):
//
//   δ_t     = r_{t+1} + γ_{t+1} φ_{t+1}ᵀθ_t − φ_tᵀθ_t
//   e_t     = γ_t λ e_{t−1} + φ_t,        e_{−1} = 0
//   θ_{t+1} = θ_t + α δ_t e_t
//
// Off-policy, with ρ_t = π(a_t|s_t)/μ(a_t|s_t) from the step, the trace is weighted per decision,
// e_t = ρ_t(γ_t λ e_{t−1} + φ_t) (Precup, Sutton & Dasgupta 2001); ρ ≡ 1 is the paper's TD(λ). This
// off-policy TD(λ) may diverge (Baird's counterexample); the gradient-TD learners (gtd_lambda.hpp) do not.
//
// This header holds the learner's hyperparameters and its full pass: the P-wide part of a step on the
// lazy state of bank_core.hpp, where θ = θ̃ + α z D and the trace's update is D += δ B. The
// change-following pass, which the other learners share, is in td_kernel.hpp.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/bank_core.hpp"
#include "nexting/learn/bank_options.hpp"
#include "nexting/learn/td_kernel.hpp"
#include "nexting/learn/trace_group.hpp"

namespace nexting {

/// TD(λ) with accumulating traces, the default learner of a learner bank; its fields are the
/// hyperparameters that every GVF of the bank shares.
struct td_lambda : detail::td_kernel {
  static constexpr trace_kind trace = trace_kind::accumulating;
  static constexpr bool two_weight_vectors = false;
  /// Whether this learner's kernel has the change-following step (active_columns.hpp).
  static constexpr bool changes_kernel = true;
  static constexpr entering_policy park_entering = entering_policy::when_most_stay;
  /// Whether the change-following step updates a constant-γ = 0 trace group eagerly (update_eager_groups);
  /// every learner here does, and one whose update has other terms there would say false.
  static constexpr bool eager_cut_groups = true;
  template <class Scalar>
  using state = detail::no_learner_state;

  /// α > 0, the step size. The paper uses 0.1 / (number of active features).
  double alpha = 0.1;

  /// Adapt the step size without tuning: the α-bound of Dabney & Barto (2012). Each trace group keeps its
  /// own α_t = min(α_{t−1}, 1 / |e_tᵀ(γ_{t+1}φ_{t+1} − φ_t)|), starting from alpha (the paper starts from 1),
  /// which keeps each update from overshooting its own target. For the accumulating and replacing traces.
  bool alpha_bound = false;

  td_lambda() = default;
  explicit td_lambda(double step_size) : alpha(step_size) {}

  void validate() const { validate_as("td_lambda"); }

  /// What a saved state must match: a bank restores only the state of a bank with the same parameters
  /// (and the bank's options that its state's layout depends on, in the middle, where checkpoints have them).
  void write_configuration(io::byte_writer& out, const bank_options& bank) const {
    out.put(alpha);
    bank.write_configuration(out);
    if (alpha_bound) out.put_string("alpha_bound");
  }

  /// Before the traces take in φ_t, and before and after the P-wide work of a step, on the calling thread
  /// (for learners that carry values from step to step; TD(λ) carries none).
  template <class Scalar, class State>
  static void before_traces(detail::bank_core<Scalar>&, State&) {}
  template <class Scalar, class State>
  static void prepare(detail::bank_core<Scalar>&, State&, const sparse_features&, const sparse_features&) {}
  template <class Scalar, class State>
  static void finish(detail::bank_core<Scalar>&, State&, const sparse_features&, const sparse_features&) {}

  /// The P-wide work of a step for internal slots [lo, hi): δ = r + γ_{t+1} φ_{t+1}ᵀθ − φ_tᵀθ (equation 3),
  /// and θ += αδe, which is D += δ B.
  template <class Scalar, class State>
  static void step_range(detail::bank_core<Scalar>& core, State&, const sparse_features& phi, const sparse_features& phi_next,
                         std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    if (count <= 0) return;
    if (core.active.enabled) return step_range_following(core, lo, hi);
    core.set_keep(lo, hi);
    auto keep = core.keep.segment(first, count), v = core.v.segment(first, count),
         v_next = core.v_next.segment(first, count);
    v.setZero();
    v_next.setZero();
    // θ stays the same while z grows: θ̃ −= α Δz D at φ_t. The same pass sums φ_tᵀθ̃ and, where φ_{t+1}
    // shares the feature, φ_{t+1}ᵀθ̃; a second pass reads the rest of φ_{t+1}.
    std::size_t next_fold = 0;
    for (feature_index j : phi) {
      core.fold_column(j, next_fold, lo, hi);
      auto column = core.theta.col(j).segment(first, count);
      column -= keep;
      v += column;
      if (phi_next.contains(j)) v_next += column;
    }
    read_rest_of_next(core, phi, phi_next, next_fold, lo, hi);
    update_from_sums(core, lo, hi);
  }

 protected:
  void validate_as(const char* name) const {
    detail::require(std::isfinite(alpha) && alpha > 0.0, name, ": alpha must be finite and > 0, got ", alpha);
  }
};

}  // namespace nexting
