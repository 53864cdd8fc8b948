#pragma once
// Emphatic TD(λ) (Sutton, Mahmood & White, JMLR 2016), off-policy, with a constant interest i:
//
//   F_t     = ρ_{t−1} γ_t F_{t−1} + i,        F_{−1} = 0   (the followon trace)
//   M_t     = λ i + (1 − λ) F_t                          (the emphasis)
//   e_t     = ρ_t (γ_t λ e_{t−1} + M_t φ_t)
//   δ_t     = r_{t+1} + γ_{t+1} φ_{t+1}ᵀθ_t − φ_tᵀθ_t
//   θ_{t+1} = θ_t + α δ_t e_t
//
// F and M depend only on γ, λ, ρ and i, which a trace group shares: so the group keeps them, as it keeps
// e, and a step stays O(active features × P). The update is TD(λ)'s on an accumulating trace whose φ_t
// comes in weighted by M_t, so ETD(λ) takes td_lambda's kernel. Unlike off-policy TD(λ) it is stable
// off-policy with linear features.

#include <cmath>
#include <cstddef>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/td_lambda.hpp"

namespace nexting {

/// ETD(λ): td_lambda's hyperparameters and the interest i that every GVF of the bank gives each state.
struct emphatic_td_lambda : td_lambda {
  /// A γ = 0 group's trace is ρ_t M_t φ_t, not the ρ_t φ_t of td_lambda's eager update.
  static constexpr bool eager_cut_groups = false;

  /// i > 0, the interest in every state; M_t and F_t scale with it.
  double interest = 1.0;

  /// Carried from step to step, per trace group: ρ_{t−1} F_{t−1}.
  template <class Scalar>
  struct state {
    std::vector<double> carried_followon;
    void resize(std::size_t, std::size_t, std::size_t groups) { carried_followon.assign(groups, 0.0); }
    void reset() { std::fill(carried_followon.begin(), carried_followon.end(), 0.0); }
    template <class Core>
    void save(io::byte_writer& out, const Core&) const {
      out.put_array(carried_followon.data(), carried_followon.size());
    }
    template <class Core>
    void restore(io::byte_reader& in, Core&) {
      in.get_array(carried_followon.data(), carried_followon.size(), "emphatic TD's followon traces");
      for (double f : carried_followon)
        detail::require(std::isfinite(f) && f >= 0.0, "learner_bank state: a followon trace is negative or not finite");
    }
    bool all_finite() const { return true; }  // F is checked where it is made, before it is used
    bool all_finite(std::size_t) const { return true; }
  };

  emphatic_td_lambda() = default;
  explicit emphatic_td_lambda(double step_size) { alpha = step_size; }

  void validate() const {
    validate_as("emphatic_td_lambda");
    detail::require(std::isfinite(interest) && interest > 0.0, "emphatic_td_lambda: interest must be finite and > 0, got ",
                    interest);
    detail::require(!alpha_bound, "emphatic_td_lambda: the alpha-bound is for td_lambda and replacing_td_lambda");
  }
  void write_configuration(io::byte_writer& out, const bank_options& bank) const {
    out.put_string("emphatic_td_lambda");
    td_lambda::write_configuration(out, bank);
    out.put(interest);
  }

  /// F_t and M_t of every group, before its trace takes in φ_t (γ_t is the group's γ_{t+1} of the last step).
  template <class Scalar>
  void before_traces(detail::bank_core<Scalar>& core, state<Scalar>& s) const {
    for (std::size_t g = 0; g < core.groups.size(); ++g) {
      auto& group = core.groups[g];
      const double followon = group.gamma_t * s.carried_followon[g] + interest;  // F_t
      group.emphasis = group.spec.lambda * interest + (1.0 - group.spec.lambda) * followon;  // M_t
      s.carried_followon[g] = group.rho * followon;
    }
  }
};

}  // namespace nexting
