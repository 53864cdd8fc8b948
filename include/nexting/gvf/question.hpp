#pragma once
// A GVF question: what to predict (the cumulant), over what timescale (γ), with which trace decay (λ),
// and under which target policy (policy.hpp; on-policy by default).

#include <utility>

#include "nexting/core/check.hpp"
#include "nexting/gvf/cumulant.hpp"
#include "nexting/gvf/gamma.hpp"
#include "nexting/gvf/policy.hpp"

namespace nexting {

template <class Cumulant, class Gamma = constant_gamma, class Policy = on_policy>
struct gvf {
  static_assert(is_cumulant_v<Cumulant>,
                "a GVF's cumulant must be callable as double(const nexting::observation&)");
  static_assert(is_constant_gamma_v<Gamma> || is_state_gamma_v<Gamma>,
                "a GVF's gamma must be nexting::constant_gamma or nexting::state_gamma<F> (see make_state_gamma)");
  static_assert(is_on_policy_v<Policy> || is_target_policy_v<Policy>,
                "a GVF's policy must be nexting::on_policy or nexting::target_policy<F> (see make_target_policy)");

  using cumulant_type = Cumulant;
  using gamma_type = Gamma;
  using policy_type = Policy;

  Cumulant cumulant;
  Gamma gamma;
  double lambda = 0.0;
  Policy policy{};

  void validate() const {
    gamma.validate();
    policy.validate();
    detail::require_unit_interval(lambda, "gvf: lambda");
  }
};

template <class Cumulant, class Gamma>
gvf<Cumulant, Gamma> make_gvf(Cumulant cumulant, Gamma gamma, double lambda) {
  return {std::move(cumulant), std::move(gamma), lambda};
}
template <class Cumulant, class Gamma, class Policy>
gvf<Cumulant, Gamma, Policy> make_gvf(Cumulant cumulant, Gamma gamma, double lambda, Policy policy) {
  return {std::move(cumulant), std::move(gamma), lambda, std::move(policy)};
}

}  // namespace nexting
