// Every learner of the bank against its own dense textbook reference (tests/reference_*.hpp), on random
// streams with constant and state-dependent γ (sometimes exactly 0), several λ, and off-policy ρ per
// trace group that is sometimes exactly 0 (which cuts the trace) and sometimes above 1. Now and then a
// step's φ_t is not the previous step's φ_{t+1}, so that the learners that carry values of φ_{t+1}
// from step to step also take their other path.

#include <catch2/catch.hpp>
#include <algorithm>
#include <limits>
#include <string>
#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

#include "nexting/learn/emphatic_td_lambda.hpp"
#include "nexting/learn/gtd_lambda.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "nexting/learn/replacing_td_lambda.hpp"
#include "nexting/learn/tdc.hpp"
#include "nexting/learn/true_online_td_lambda.hpp"
#include "reference_emphatic_td_lambda.hpp"
#include "reference_gtd_lambda.hpp"
#include "reference_replacing_td_lambda.hpp"
#include "reference_tdc.hpp"
#include "reference_td_lambda.hpp"
#include "reference_true_online_td_lambda.hpp"
#include "error_tracker.hpp"
#include "off_policy_problem.hpp"
#include "smooth_stream.hpp"

using namespace nexting;
using nexting::testing::error_tracker;
using nexting::testing::smooth_stream;
using namespace nexting::testing;  // the shared off-policy problem

namespace {

template <class Scalar>
constexpr double tolerance = std::is_same_v<Scalar, double> ? 1e-9 : 1e-4;

// Three cumulants per group: a sensor, a feature component and a product of sensors.
double cumulant(std::size_t kind, const Eigen::VectorXd& next, const sparse_features& phi_next) {
  if (kind == 0) return next[2];
  if (kind == 1) return phi_next.contains(phi_next.dimension() / 3) ? 1.0 : 0.0;
  return 4.0 * next[0] * next[3];
}

template <class Bank, class Reference>
double weight_error(const Bank& bank, const Reference& reference, bool secondary) {
  double worst = 0.0;
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const auto pick = [&](const auto& of_bank, const auto& of_reference) {
      if constexpr (Bank::learner_type::two_weight_vectors)
        if (secondary) return std::make_pair(bank.secondary_weights(i), &reference.secondary_weights(i));
      return std::make_pair(of_bank, &of_reference);
    };
    const auto [mine, theirs_pointer] = pick(bank.weights(i), reference.weights(i));
    const std::vector<double>& theirs = *theirs_pointer;
    double error = 0.0, scale = 1e-300;
    for (std::size_t j = 0; j < theirs.size(); ++j) {
      error = std::max(error, std::abs(static_cast<double>(mine[static_cast<Eigen::Index>(j)]) - theirs[j]));
      scale = std::max(scale, std::abs(theirs[j]));
    }
    worst = std::max(worst, error / scale);
  }
  return worst;
}

struct comparison {
  double predictions = 0, td_errors = 0, weights = 0, secondary_weights = 0;
  double cut_share = 0;  // the share of group steps with ρ = 0
  std::size_t parked = 0;  // the most parked features after a step (the change-following step)
};

// Runs a bank and its reference side by side. make_reference(n, lambdas) builds the reference for the
// P GVFs; GVF i uses group i % groups, interleaved so that the bank's regrouping is exercised.
template <class Scalar, class Learner, class MakeReference>
comparison compare(const Learner& params, const bank_options& options, const std::vector<trace_group>& groups,
                   MakeReference make_reference, std::size_t steps, std::uint64_t seed, std::size_t threads = 1,
                   std::size_t copies = 1) {
  smooth_stream stream(seed);
  std::mt19937_64 rng(seed + 100);
  std::discrete_distribution<int> act(std::begin(behaviour), std::end(behaviour));
  const std::size_t group_count = groups.size(), p = 3 * group_count * copies;
  std::vector<std::size_t> group_of(p);
  std::vector<double> lambdas(p);
  for (std::size_t i = 0; i < p; ++i) {
    group_of[i] = i % group_count;
    lambdas[i] = groups[group_of[i]].lambda;
  }
  learner_bank<Scalar, Learner> bank(stream.dimension(), groups, group_of, params, options);
  bank.set_threads(threads);
  auto reference = make_reference(stream.dimension(), lambdas);

  using vector = typename learner_bank<Scalar, Learner>::vector;
  vector r(p), gammas(group_count), rhos(group_count);
  std::vector<double> r_ref(p), gammas_ref(p), rhos_ref(p);
  error_tracker predictions(p), td_errors(p);
  std::size_t cuts = 0, parked = 0;
  sparse_features phi(stream.dimension());
  for (std::size_t t = 0; t < steps; ++t) {
    if (t % 97 == 50) stream.advance();  // now and then a φ_t that is not the last φ_{t+1}
    phi = stream.features();
    const int action = act(rng);
    stream.advance();
    const auto& next = stream.sensors();
    for (std::size_t g = 0; g < group_count; ++g) {
      gammas[g] = static_cast<Scalar>(next_gamma(groups[g], g, next));
      rhos[g] = static_cast<Scalar>(rho(g, action));
      cuts += rhos[g] == 0;
    }
    for (std::size_t i = 0; i < p; ++i) {
      const std::size_t kind = i / group_count;  // copies of the three cumulants, each scaled differently
      r[i] = static_cast<Scalar>((1.0 + 0.25 * static_cast<double>(kind / 3)) * cumulant(kind % 3, next, stream.features()));
      r_ref[i] = static_cast<double>(r[i]);
      gammas_ref[i] = static_cast<double>(gammas[group_of[i]]);
      rhos_ref[i] = static_cast<double>(rhos[group_of[i]]);
    }
    bank.step(phi, stream.features(), r, gammas, rhos);
    reference.step(phi, stream.features(), r_ref, gammas_ref, rhos_ref);
    parked = std::max(parked, bank.parked_features());
    for (std::size_t i = 0; i < p; ++i) {
      predictions.add(i, bank.predictions()[static_cast<Eigen::Index>(i)], reference.predictions()[i]);
      td_errors.add(i, bank.td_errors()[static_cast<Eigen::Index>(i)], reference.td_errors()[i]);
    }
  }
  comparison c;
  c.predictions = predictions.worst_relative();
  c.td_errors = td_errors.worst_relative();
  c.weights = weight_error(bank, reference, false);
  if constexpr (Learner::two_weight_vectors) c.secondary_weights = weight_error(bank, reference, true);
  c.cut_share = static_cast<double>(cuts) / static_cast<double>(steps * group_count);
  c.parked = parked;
  return c;
}

template <class Scalar>
void check(const comparison& c, bool follows_changes) {
  INFO("predictions " << c.predictions << ", TD errors " << c.td_errors << ", weights " << c.weights
                      << ", second weights " << c.secondary_weights << "; rho = 0 in " << c.cut_share
                      << " of group steps; at most " << c.parked << " parked features");
  CHECK(c.predictions <= tolerance<Scalar>);
  CHECK(c.td_errors <= tolerance<Scalar>);
  CHECK(c.weights <= tolerance<Scalar>);
  CHECK(c.secondary_weights <= tolerance<Scalar>);
  CHECK(c.cut_share > 0.02);  // the policy that never takes action 3 cuts its traces
  if (follows_changes)
    CHECK(c.parked > 8);  // of 17 active features: the step did follow the changes
  else
    CHECK(c.parked == 0);
}

// Each learner with its reference, over 6000 steps on one thread, and on two and three threads with 12
// GVFs per trace group (uneven ranges that cut trace groups); with the change-following step where the
// learner has it (rebasing every 1000 steps, and every 7), and with the full pass.
template <class Scalar, class Learner, class MakeReference>
void prove(const Learner& params, const std::vector<trace_group>& groups, MakeReference make_reference) {
  const bank_options following;
  const bool follows = Learner::changes_kernel;
  for (std::uint64_t seed : {1u, 2u}) {
    INFO("seed " << seed << ", 1 thread");
    check<Scalar>(compare<Scalar>(params, following, groups, make_reference, 6000, seed), follows);
  }
  if (follows) {
    bank_options often, full;
    often.rebase_every = 7;
    full.follow_changes = false;
    {
      INFO("rebasing every 7 steps");
      check<Scalar>(compare<Scalar>(params, often, groups, make_reference, 3000, 4), true);
    }
    INFO("the full pass");
    check<Scalar>(compare<Scalar>(params, full, groups, make_reference, 6000, 1), false);
  }
  if (learner_bank<Scalar, Learner>::max_threads() == 1) {
    WARN("this build has no OpenMP: only one thread to test");
    return;
  }
  for (std::size_t threads : {2u, 3u}) {
    INFO(threads << " threads, " << 12 * groups.size() << " GVFs");
    check<Scalar>(compare<Scalar>(params, following, groups, make_reference, 6000, 3, threads, 4), follows);
  }
}

constexpr double alpha = 0.1 / 17.0;  // 0.1 / active features, as in the paper

}  // namespace

TEMPLATE_TEST_CASE("off-policy TD(lambda) with rho-weighted traces equals its textbook reference", "[learners][reference]",
                   float, double) {
  td_lambda params;
  params.alpha = alpha;
  prove<TestType>(params, mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_td_lambda(n, std::move(lambdas), alpha);
  });
}

TEMPLATE_TEST_CASE("TD(lambda) with replacing traces equals its textbook reference", "[learners][reference]", float,
                   double) {
  prove<TestType>(replacing_td_lambda(alpha), mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_replacing_td_lambda(n, std::move(lambdas), alpha);
  });
}

TEMPLATE_TEST_CASE("true-online TD(lambda) equals its textbook reference", "[learners][reference]", float, double) {
  prove<TestType>(true_online_td_lambda(alpha), mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_true_online_td_lambda(n, std::move(lambdas), alpha);
  });
}

TEMPLATE_TEST_CASE("GTD(lambda) equals its textbook reference with e'w carried in O(1)", "[learners][reference]", float,
                   double) {
  prove<TestType>(gtd_lambda(alpha, alpha / 10), mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_gtd_lambda(n, std::move(lambdas), alpha, alpha / 10);
  });
}

TEMPLATE_TEST_CASE("TDC equals its textbook reference", "[learners][reference]", float, double) {
  prove<TestType>(tdc(alpha, alpha / 10), tdc_groups, [](std::size_t n, const std::vector<double>& lambdas) {
    return nexting::testing::reference_tdc(n, lambdas.size(), alpha, alpha / 10);
  });
}

// Off-policy, the emphasis M_t grows to about (1 − λ) i / (1 − γ): 500 in the group with γ = 0.999 and
// λ = 0.5, where the paper's α would take steps of α M |φ| ≈ 50 and diverge. ETD(λ) takes its α scaled down
// by that, as its users do (Sutton, Mahmood & White 2016, section 7).
constexpr double emphatic_alpha = alpha / 200.0;

TEMPLATE_TEST_CASE("emphatic TD(lambda) equals its textbook reference", "[learners][reference]", float, double) {
  prove<TestType>(emphatic_td_lambda(emphatic_alpha), mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_emphatic_td_lambda(n, std::move(lambdas), emphatic_alpha);
  });
  emphatic_td_lambda interested(emphatic_alpha);
  interested.interest = 0.5;
  prove<TestType>(interested, mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_emphatic_td_lambda(n, std::move(lambdas), emphatic_alpha, 0.5);
  });
}

TEMPLATE_TEST_CASE("the alpha-bound of TD(lambda) equals its textbook reference", "[learners][reference]", float,
                   double) {
  td_lambda params;
  params.alpha = 1.0;  // Dabney & Barto's untuned start: the bound brings it down
  params.alpha_bound = true;
  prove<TestType>(params, mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_td_lambda(n, std::move(lambdas), 1.0, true);
  });
  replacing_td_lambda replacing(1.0);
  replacing.alpha_bound = true;
  prove<TestType>(replacing, mixed_groups, [](std::size_t n, std::vector<double> lambdas) {
    return nexting::testing::reference_replacing_td_lambda(n, std::move(lambdas), 1.0, true);
  });
}

TEST_CASE("the alpha-bound lowers each group's step size on its own, and survives a checkpoint", "[learners]") {
  td_lambda params;
  params.alpha = 1.0;
  params.alpha_bound = true;
  smooth_stream stream(4);
  learner_bank<double> bank(stream.dimension(), mixed_groups, {0, 1, 2, 3, 4, 5, 6}, params);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(7, 0.5), gammas(7);
  const auto step = [&] {
    const sparse_features phi = stream.features();
    stream.advance();
    for (std::size_t g = 0; g < 7; ++g) gammas[static_cast<Eigen::Index>(g)] = next_gamma(mixed_groups[g], g, stream.sensors());
    bank.step(phi, stream.features(), r, gammas);
  };
  for (int t = 0; t < 200; ++t) step();
  // |e'(γ'φ' − φ)| is about |φ| = 17 for γ = 0 (e = φ) and less where φ' shares features with the trace.
  CHECK(bank.step_size(0) <= 1.0 / 17 + 1e-12);
  CHECK(bank.step_size(0) != bank.step_size(4));
  for (std::size_t g = 0; g < 7; ++g) CHECK(bank.step_size(g) < 1.0);
  learner_bank<double> copy(stream.dimension(), mixed_groups, {0, 1, 2, 3, 4, 5, 6}, params);
  copy.restore_state(bank.save_state());
  for (std::size_t g = 0; g < 7; ++g) CHECK(copy.step_size(g) == bank.step_size(g));
  td_lambda fixed = params;
  fixed.alpha_bound = false;
  learner_bank<double> other(stream.dimension(), mixed_groups, {0, 1, 2, 3, 4, 5, 6}, fixed);
  CHECK_THROWS_WITH(other.restore_state(bank.save_state()), Catch::Contains("other features, GVFs"));
}

TEST_CASE("learners refuse what they cannot learn, naming it", "[learners][errors]") {
  const std::vector<std::size_t> one_gvf = {0};
  CHECK_THROWS_WITH((learner_bank<float, tdc>(10, {trace_group::constant(0.9, 0.5)}, one_gvf, tdc(0.1, 0.01))),
                    Catch::Contains("tdc: trace group 0 has lambda 0.5"));
  CHECK_THROWS_WITH((learner_bank<float, gtd_lambda>(10, {trace_group::constant(0.9, 0.5)}, one_gvf, gtd_lambda(0.1, 0.0))),
                    Catch::Contains("gtd_lambda: beta must be finite and > 0"));
  gtd_lambda bounded(0.1, 0.01);
  bounded.alpha_bound = true;
  CHECK_THROWS_WITH((learner_bank<float, gtd_lambda>(10, {trace_group::constant(0.9, 0.5)}, one_gvf, bounded)),
                    Catch::Contains("alpha-bound"));
  true_online_td_lambda dutch(0.1);
  dutch.alpha_bound = true;
  CHECK_THROWS_WITH((learner_bank<float, true_online_td_lambda>(10, {trace_group::constant(0.9, 0.5)}, one_gvf, dutch)),
                    Catch::Contains("alpha-bound"));
  CHECK_THROWS_WITH((learner_bank<float, replacing_td_lambda>(10, {trace_group::constant(0.9, 0.5)}, one_gvf,
                                                              replacing_td_lambda(-1.0))),
                    Catch::Contains("replacing_td_lambda: alpha must be finite and > 0"));

  learner_bank<float, gtd_lambda> bank(4, {trace_group::constant(0.9, 0.5), trace_group::constant(0.5, 0.5)}, {0, 1},
                                       gtd_lambda(0.1, 0.01));
  const sparse_features phi(4, {0, 1}), phi_next(4, {1, 2});
  Eigen::VectorXf r(2), gammas(2), rhos(2);
  r << 1, 2;
  gammas << 0.9f, 0.5f;
  rhos << 1.0f, 1.5f;
  bank.step(phi, phi_next, r, gammas, rhos);
  const std::string before = bank.save_state();
  rhos << 1.0f, -0.5f;
  CHECK_THROWS_WITH(bank.step(phi, phi_next, r, gammas, rhos), Catch::Contains("rho_t of trace group 1 must be a finite number >= 0"));
  rhos << std::numeric_limits<float>::quiet_NaN(), 1.0f;
  CHECK_THROWS_WITH(bank.step(phi, phi_next, r, gammas, rhos), Catch::Contains("rho_t of trace group 0"));
  Eigen::VectorXf three(3);
  three << 1, 1, 1;
  CHECK_THROWS_WITH(bank.step(phi, phi_next, r, gammas, three), Catch::Contains("got 3 values of rho_t, expected one per trace group (2)"));
  CHECK(bank.save_state() == before);

  // A state of one learner is refused by a bank of another, even with the same groups and step size.
  learner_bank<float, tdc> other(4, {trace_group::constant(0.9, 0.0), trace_group::constant(0.5, 0.0)}, {0, 1}, tdc(0.1, 0.01));
  CHECK_THROWS_WITH(other.restore_state(before), Catch::Contains("learner or parameters"));
  learner_bank<float, replacing_td_lambda> replacing(4, {trace_group::constant(0.9, 0.5), trace_group::constant(0.5, 0.5)},
                                                     {0, 1}, replacing_td_lambda(0.1));
  learner_bank<float> accumulating(4, {trace_group::constant(0.9, 0.5), trace_group::constant(0.5, 0.5)}, {0, 1},
                                   td_lambda{0.1});
  CHECK_THROWS_WITH(replacing.restore_state(accumulating.save_state()), Catch::Contains("learner or parameters"));
}
