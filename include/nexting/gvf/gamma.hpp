#pragma once
// Discount functions γ. A constant γ sets a fixed timescale, about 1/(1−γ) steps. Section 6 of the
// paper lets γ depend on the state: the return becomes G_t = Σ_k (Π_{j=1}^{k} γ_{t+j}) r_{t+k+1}, the TD
// error uses γ_{t+1} and the trace decays with γ_t. A state-dependent γ is a function of the next
// observation, named: GVFs whose γ-functions have the same name (and the same λ) share one trace, so
// the name must identify the function.

#include <string>
#include <type_traits>
#include <utility>

#include "nexting/core/check.hpp"
#include "nexting/gvf/observation.hpp"

namespace nexting {

struct constant_gamma {
  double value = 0.0;

  double operator()(const observation& /*next*/) const { return value; }
  void validate() const { detail::require_unit_interval(value, "constant_gamma"); }
};

/// γ_{t+1} = function(observation_{t+1}), which must return a value in [0, 1].
template <class Function>
struct state_gamma {
  std::string name;
  Function function;

  double operator()(const observation& next) const { return static_cast<double>(function(next)); }
  void validate() const { detail::require(!name.empty(), "state_gamma: a state-dependent gamma needs a name"); }
};

template <class Function>
state_gamma<std::decay_t<Function>> make_state_gamma(std::string name, Function&& function) {
  return {std::move(name), std::forward<Function>(function)};
}

/// True for constant_gamma: its value is known when the question is made.
template <class G>
inline constexpr bool is_constant_gamma_v = std::is_same_v<std::remove_cv_t<G>, constant_gamma>;

template <class G>
struct is_state_gamma : std::false_type {};
template <class Function>
struct is_state_gamma<state_gamma<Function>> : std::true_type {};
/// True for state_gamma<F>: its value comes from the next observation.
template <class G>
inline constexpr bool is_state_gamma_v = is_state_gamma<std::remove_cv_t<G>>::value;

/// True when G can be called on an observation and returns something convertible to double.
template <class G>
inline constexpr bool is_gamma_v = std::is_invocable_r_v<double, const G&, const observation&>;

}  // namespace nexting
