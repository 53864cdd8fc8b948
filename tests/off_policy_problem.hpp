#pragma once
// The off-policy problem that the learner tests share (test_learners.cpp against the dense references,
// test_learner_identity.cpp against recorded hashes): its trace groups, their γ_{t+1}, and ρ_t of a
// behaviour with four actions.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "nexting/learn/trace_group.hpp"

namespace nexting::testing {

// Seven traces: γ = 0; λ = 0; γ near 1; two state-dependent γ, one of which is sometimes exactly 0.
inline const std::vector<trace_group> mixed_groups = {
    trace_group::constant(0.0, 0.9),  trace_group::constant(0.5, 0.0),   trace_group::constant(0.9, 0.9),
    trace_group::constant(0.99, 0.9), trace_group::constant(0.999, 0.5), trace_group::state_dependent(0.9),
    trace_group::state_dependent(0.9)};
// TDC's: every λ = 0.
inline const std::vector<trace_group> tdc_groups = {trace_group::constant(0.0, 0.0), trace_group::constant(0.5, 0.0),
                                                    trace_group::constant(0.9, 0.0), trace_group::constant(0.99, 0.0),
                                                    trace_group::state_dependent(0.0)};

/// γ_{t+1} of group g (its place `index` among the groups) at the next sensors.
inline double next_gamma(const trace_group& g, std::size_t index, const Eigen::VectorXd& next) {
  if (g.constant_gamma) return *g.constant_gamma;
  if (index % 2 == 1) return next[0] > 0.8 ? 0.1 : 0.95;  // like the paper's power GVF
  return next[1] < 0.25 ? 0.0 : 0.9;
}

// The behaviour picks one of four actions, μ = (0.4, 0.3, 0.2, 0.1). Group g's target policy: the
// behaviour itself for g = 0 (ρ ≡ 1), otherwise one of three, one of which never takes action 3 (ρ = 0
// there). They keep ρ ≤ 2.5, where off-policy TD(λ) stays bounded on this stream: where it diverges, even
// a float textbook implementation parts from the double one by more than the tolerance.
inline constexpr double behaviour[4] = {0.4, 0.3, 0.2, 0.1};
inline constexpr double targets[3][4] = {{0.5, 0.3, 0.1, 0.1}, {0.45, 0.35, 0.2, 0.0}, {0.25, 0.25, 0.25, 0.25}};
inline double rho(std::size_t group, int action) {
  if (group == 0) return 1.0;
  return targets[group % 3][action] / behaviour[action];
}

}  // namespace nexting::testing
