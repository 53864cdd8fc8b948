#pragma once
// A GVF question: what to predict (the cumulant), over what timescale (γ), with which trace decay (λ).

#include <utility>

#include "nexting/core/check.hpp"
#include "nexting/gvf/cumulant.hpp"
#include "nexting/gvf/gamma.hpp"

namespace nexting {

template <class Cumulant, class Gamma = constant_gamma>
struct gvf {
  static_assert(is_cumulant_v<Cumulant>,
                "a GVF's cumulant must be callable as double(const nexting::observation&)");
  static_assert(is_constant_gamma_v<Gamma> || is_state_gamma_v<Gamma>,
                "a GVF's gamma must be nexting::constant_gamma or nexting::state_gamma<F> (see make_state_gamma)");

  using cumulant_type = Cumulant;
  using gamma_type = Gamma;

  Cumulant cumulant;
  Gamma gamma;
  double lambda = 0.0;

  void validate() const {
    gamma.validate();
    detail::require_unit_interval(lambda, "gvf: lambda");
  }
};

template <class Cumulant, class Gamma>
gvf<Cumulant, Gamma> make_gvf(Cumulant cumulant, Gamma gamma, double lambda) {
  return {std::move(cumulant), std::move(gamma), lambda};
}

}  // namespace nexting
