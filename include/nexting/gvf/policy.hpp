#pragma once
// Target policies. A GVF asks about what would happen if the agent followed a target policy π; the
// data come from one behaviour μ. Each step the behaviour says which action a_t it took and with what
// probability μ(a_t|s_t); a question's target policy gives π(a_t|s_t) for the observation at which a_t
// was chosen, and the learner weights the step by ρ_t = π(a_t|s_t)/μ(a_t|s_t) (the Horde paper, Sutton
// et al. 2011). An on-policy question has the behaviour as its target: ρ ≡ 1. Questions whose target
// policies have the same name (and the same γ and λ) share one trace, so the name must identify the policy.

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>

#include "nexting/core/check.hpp"
#include "nexting/gvf/observation.hpp"

namespace nexting {

/// The action a_t that the behaviour took at s_t, and μ(a_t|s_t), the probability it had of taking it.
struct behaviour_action {
  std::size_t action = 0;
  double probability = 1.0;

  void validate() const {
    detail::require(std::isfinite(probability) && probability > 0.0 && probability <= 1.0,
                    "behaviour_action: the behaviour's probability of the action taken must be in (0, 1], got ",
                    probability);
  }
};

/// The behaviour itself as the target: the question is on-policy, ρ ≡ 1.
struct on_policy {
  void validate() const {}
};

/// π(a|s) = probability(s, a), for the observation s at which the action a was chosen; in [0, 1].
template <class Function>
struct target_policy {
  std::string name;
  Function probability;

  double operator()(const observation& now, std::size_t action) const {
    return static_cast<double>(probability(now, action));
  }
  void validate() const { detail::require(!name.empty(), "target_policy: a target policy needs a name"); }
};

template <class Function>
target_policy<std::decay_t<Function>> make_target_policy(std::string name, Function&& probability) {
  return {std::move(name), std::forward<Function>(probability)};
}

/// True for on_policy.
template <class P>
inline constexpr bool is_on_policy_v = std::is_same_v<std::remove_cv_t<P>, on_policy>;

template <class P>
struct is_target_policy : std::false_type {};
template <class Function>
struct is_target_policy<target_policy<Function>> : std::true_type {};
/// True for target_policy<F>.
template <class P>
inline constexpr bool is_target_policy_v = is_target_policy<std::remove_cv_t<P>>::value;

}  // namespace nexting
