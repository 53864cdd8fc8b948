#pragma once
// Target policies of the pen, and the Monte Carlo truth of a target policy's GVFs.
//
// The behaviour follows the wall with exploration p (pen_simulator): the rule's action with 1 − p and
// each of the 7 moving actions with p/7. A target policy of the same family with another exploration q
// is close enough to the behaviour that ρ = π/μ stays bounded (at most 1/(1 − p + p/7) on the rule's
// action and q/p on the others), so off-policy learners can learn it from the behaviour's one stream.
//
// Its true GVF values come from the simulator itself: from a state s_t, K copies of the simulator, each
// with fresh noise, follow the target policy, and the discounted cumulants are averaged (a Monte Carlo
// estimate with its standard error).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/critterbot/pen_simulator.hpp"
#include "nexting/gvf/observation.hpp"

namespace nexting::critterbot {

/// The wall-following rule with exploration q: the rule's action with 1 − q, each moving action with q/7.
struct exploring_rule {
  double exploration = 0.0;
  pen_options options{};

  void validate() const {
    detail::require(std::isfinite(exploration) && exploration >= 0.0 && exploration <= 1.0,
                    "exploring_rule: exploration must be in [0, 1], got ", exploration);
  }
  /// π(a|s) for raw sensor readings s.
  double probability(const Eigen::Ref<const Eigen::VectorXd>& raw, pen_action a) const {
    const double q = exploration;
    return (a == pen_simulator::rule_action(raw, options) ? 1.0 - q : 0.0) +
           (a == pen_action::stop ? 0.0 : q / pen_simulator::moving_action_count);
  }
  /// π(a|s) as a question's target policy sees it (the observation at which a was chosen).
  double operator()(const observation& now, std::size_t a) const {
    return probability(now.sensors, static_cast<pen_action>(a));
  }
  /// An action drawn from π(·|s) with the uniform number u in [0, 1).
  pen_action sample(const Eigen::Ref<const Eigen::VectorXd>& raw, double u) const {
    if (u >= exploration) return pen_simulator::rule_action(raw, options);
    const auto pick = static_cast<std::size_t>(u / exploration * static_cast<double>(pen_simulator::moving_action_count));
    return static_cast<pen_action>(1 + std::min<std::size_t>(pick, pen_simulator::moving_action_count - 1));
  }
};

/// A Monte Carlo estimate: the mean of the roll-outs' returns and its standard error.
struct return_estimate {
  double mean = 0.0, standard_error = 0.0;
};

/// The returns G_t = Σ_{k<horizon} γ^k c_{t+k+1} of m cumulants under `policy` from the simulator's
/// current state, over `rollouts` copies, copy k reseeded with seed + k (its actions drawn from its own
/// generator, seeded alike). cumulants(raw, out) writes the m cumulants of raw sensor readings into out;
/// gammas holds the m discounts. The simulator itself is not changed.
template <class Policy, class Cumulants>
std::vector<return_estimate> monte_carlo_returns(const pen_simulator& from, const Policy& policy, Cumulants&& cumulants,
                                                 const std::vector<double>& gammas, std::size_t rollouts,
                                                 std::size_t horizon, std::uint64_t seed) {
  detail::require(rollouts >= 2, "monte_carlo_returns: need at least 2 roll-outs for a standard error, got ", rollouts);
  detail::require(horizon >= 1, "monte_carlo_returns: the horizon must be at least 1 step");
  for (double g : gammas) detail::require_unit_interval(g, "monte_carlo_returns: gamma");
  const auto m = static_cast<Eigen::Index>(gammas.size());
  Eigen::VectorXd c(m), sum = Eigen::VectorXd::Zero(m), sum_squares = Eigen::VectorXd::Zero(m);
  for (std::size_t k = 0; k < rollouts; ++k) {
    pen_simulator sim = from;
    sim.reseed(seed + k);
    std::mt19937_64 choices(seed + k);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(m), discount = Eigen::VectorXd::Ones(m);
    for (std::size_t h = 0; h < horizon; ++h) {
      const double u = static_cast<double>(choices() >> 11) * 0x1.0p-53;
      const Eigen::VectorXd& raw = sim.step(policy.sample(sim.sensors(), u));
      cumulants(raw, c);
      g += discount.cwiseProduct(c);
      for (Eigen::Index i = 0; i < m; ++i) discount[i] *= gammas[static_cast<std::size_t>(i)];
    }
    sum += g;
    sum_squares += g.cwiseProduct(g);
  }
  std::vector<return_estimate> out(gammas.size());
  const auto k = static_cast<double>(rollouts);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double mean = sum[i] / k, variance = std::max(0.0, (sum_squares[i] - k * mean * mean) / (k - 1));
    out[static_cast<std::size_t>(i)] = {mean, std::sqrt(variance / k)};
  }
  return out;
}

}  // namespace nexting::critterbot
