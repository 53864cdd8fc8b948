#include "nexting/learn/learner_bank.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <type_traits>
#include <limits>
#include <vector>

#include "reference_td_lambda.hpp"
#include "error_tracker.hpp"
#include "smooth_stream.hpp"

using nexting::bank_options;
using nexting::learner_bank;
using nexting::sparse_features;
using nexting::td_lambda;
using nexting::trace_group;
using nexting::testing::reference_td_lambda;
using nexting::testing::error_tracker;
using nexting::testing::smooth_stream;

namespace {

template <class Scalar>
struct tolerance;
template <>
struct tolerance<double> {
  static constexpr double relative = 1e-9;
};
template <>
struct tolerance<float> {
  static constexpr double relative = 1e-4;
};

// Seven traces: γ = 0; λ = 0; γ near 1 (0.99 with λ = 0.9, 0.999 with λ = 0.5); and two state-dependent γ, one of
// which is sometimes exactly 0.
const std::vector<trace_group> mixed_groups = {
    trace_group::constant(0.0, 0.9),  trace_group::constant(0.5, 0.0),   trace_group::constant(0.9, 0.9),
    trace_group::constant(0.99, 0.9), trace_group::constant(0.999, 0.5), trace_group::state_dependent(0.9),
    trace_group::state_dependent(0.9)};

double next_gamma(std::size_t group, const Eigen::VectorXd& next) {
  const trace_group& g = mixed_groups[group];
  if (g.constant_gamma) return *g.constant_gamma;
  if (group == 5) return next[0] > 0.8 ? 0.1 : 0.95;  // like the paper's power GVF
  return next[1] < 0.25 ? 0.0 : 0.9;
}

// Three cumulants per group: a sensor, a feature component and a product of sensors.
double cumulant(std::size_t kind, const Eigen::VectorXd& next, const sparse_features& phi_next) {
  if (kind == 0) return next[2];
  if (kind == 1) return phi_next.contains(phi_next.dimension() / 3) ? 1.0 : 0.0;
  return 4.0 * next[0] * next[3];
}

struct comparison {
  double predictions, td_errors, weights;
  std::size_t renormalised_traces;
  double synchronised_traces = 0.0;  // the worst relative error of trace(g) after synchronise()
  std::size_t parked = 0;            // the most parked features after a step (change-following step)
};

template <class Scalar>
comparison compare_with_reference(std::size_t steps, const bank_options& options, std::uint64_t seed, std::size_t threads = 1,
                                  std::size_t copies = 1, std::size_t synchronise_every = 0, std::size_t jump_every = 0) {
  smooth_stream stream(seed);
  const std::size_t groups = mixed_groups.size(), p = 3 * groups * copies;
  std::vector<std::size_t> group_of(p);
  std::vector<double> lambdas(p);
  for (std::size_t i = 0; i < p; ++i) {
    group_of[i] = i % groups;  // interleaved, so the bank's internal regrouping is exercised
    lambdas[i] = mixed_groups[group_of[i]].lambda;
  }
  const td_lambda params{0.1 / 17.0};  // 0.1 / active features, as in the paper
  learner_bank<Scalar> bank(stream.dimension(), mixed_groups, group_of, params, options);
  bank.set_threads(threads);
  reference_td_lambda reference(stream.dimension(), lambdas, params.alpha);

  using vector = typename learner_bank<Scalar>::vector;
  vector r(p), gammas(groups);
  std::vector<double> r_ref(p), gammas_ref(p);
  error_tracker predictions(p), td_errors(p);
  double result_traces = 0.0;
  std::size_t parked = 0;
  sparse_features phi(stream.dimension());
  for (std::size_t t = 0; t < steps; ++t) {
    if (jump_every > 0 && t % jump_every == jump_every - 1)  // φ_t is not the last step's φ_{t+1}
      for (int k = 0; k < 3; ++k) stream.advance();
    phi = stream.features();
    stream.advance();
    const auto& next = stream.sensors();
    for (std::size_t g = 0; g < groups; ++g) gammas[g] = static_cast<Scalar>(next_gamma(g, next));
    for (std::size_t i = 0; i < p; ++i) {
      const std::size_t kind = i / groups;  // copies of the three cumulants, each scaled differently
      r[i] = static_cast<Scalar>((1.0 + 0.25 * static_cast<double>(kind / 3)) * cumulant(kind % 3, next, stream.features()));
      r_ref[i] = static_cast<double>(r[i]);
      gammas_ref[i] = static_cast<double>(gammas[group_of[i]]);
    }
    bank.step(phi, stream.features(), r, gammas);
    reference.step(phi, stream.features(), r_ref, gammas_ref);
    parked = std::max(parked, bank.parked_features());
    for (std::size_t i = 0; i < p; ++i) {
      predictions.add(i, bank.predictions()[i], reference.predictions()[i]);
      td_errors.add(i, bank.td_errors()[i], reference.td_errors()[i]);
    }
    if (synchronise_every > 0 && t % synchronise_every == synchronise_every - 1) {
      bank.synchronise();
      for (std::size_t i = 0; i < p; ++i) {
        // After synchronise() the stored matrix is θ itself, and z is the trace e (of step t + 1's start,
        // i.e. e_t, before the next decay).
        const auto theta = bank.weights(i);
        const auto stored = bank.stored_weights().row(static_cast<Eigen::Index>(bank.storage_slot(i)));
        for (std::size_t j = 0; j < stream.dimension(); ++j) REQUIRE(stored[j] == theta[j]);
        const auto& z = bank.trace(group_of[i]);
        REQUIRE(bank.trace_scale(group_of[i]) == 1.0);
        double error = 0.0, scale = 1e-300;
        for (std::size_t j = 0; j < stream.dimension(); ++j) {
          error = std::max(error, std::abs(z[j] - reference.trace(i)[j]));
          scale = std::max(scale, std::abs(reference.trace(i)[j]));
        }
        result_traces = std::max(result_traces, error / scale);
      }
    }
  }
  double weights = 0.0;
  for (std::size_t i = 0; i < p; ++i) {
    const auto theta = bank.weights(i);
    double error = 0.0, scale = 1e-300;
    for (std::size_t j = 0; j < stream.dimension(); ++j) {
      error = std::max(error, std::abs(theta[j] - reference.weights(i)[j]));
      scale = std::max(scale, std::abs(reference.weights(i)[j]));
    }
    weights = std::max(weights, error / scale);
  }
  return {predictions.worst_relative(), td_errors.worst_relative(), weights, bank.trace_support(3), result_traces, parked};
}

}  // namespace

TEMPLATE_TEST_CASE("learner_bank equals the textbook TD(lambda) over 6000 steps", "[learner_bank][reference]", float,
                   double) {
  const std::uint64_t seed = GENERATE(1u, 2u);
  const comparison c = compare_with_reference<TestType>(6000, bank_options{}, seed);
  INFO("seed " << seed << ": predictions " << c.predictions << ", TD errors " << c.td_errors << ", weights "
               << c.weights);
  CHECK(c.predictions <= tolerance<TestType>::relative);
  CHECK(c.td_errors <= tolerance<TestType>::relative);
  CHECK(c.weights <= tolerance<TestType>::relative);
  CHECK(c.renormalised_traces > 0);
}

TEMPLATE_TEST_CASE("the change-following step equals the textbook TD(lambda) with rebases and jumps",
                   "[learner_bank][reference]", float, double) {
  bank_options options;
  struct variant {
    std::uint64_t rebase_every;
    std::size_t jump_every, synchronise_every;
  };
  // Rebases every step, every 7 steps and rarely; φ_t that is not the last φ_{t+1} every 11 steps; and
  // synchronise() (which takes every column out of the parked set) every 97 steps.
  for (const variant v : {variant{1, 0, 0}, variant{7, 0, 0}, variant{1000, 0, 0}, variant{7, 11, 0},
                          variant{1000, 11, 97}}) {
    options.rebase_every = v.rebase_every;
    const comparison c = compare_with_reference<TestType>(3000, options, 5, 1, 1, v.synchronise_every, v.jump_every);
    INFO("rebase every " << v.rebase_every << ", jump every " << v.jump_every << ", synchronise every "
                         << v.synchronise_every << ": predictions " << c.predictions << ", TD errors " << c.td_errors
                         << ", weights " << c.weights << ", at most " << c.parked << " parked features");
    CHECK(c.parked > 8);  // of 17 active features: the step did follow the changes
    CHECK(c.predictions <= tolerance<TestType>::relative);
    CHECK(c.td_errors <= tolerance<TestType>::relative);
    CHECK(c.weights <= tolerance<TestType>::relative);
  }
}

/// The bank's options with the change-following step or the full pass.
static bank_options following(bool follow_changes) {
  bank_options options;
  options.follow_changes = follow_changes;
  return options;
}

TEMPLATE_TEST_CASE("the change-following step learns what the full pass learns", "[learner_bank]", float, double) {
  smooth_stream stream(9);
  const td_lambda params{0.1 / 17.0};
  const std::vector<std::size_t> group_of = {0, 1, 2, 3, 4, 5, 6, 2, 3};
  learner_bank<TestType> a(stream.dimension(), mixed_groups, group_of, params, following(true)),
      b(stream.dimension(), mixed_groups, group_of, params, following(false));
  using vector = typename learner_bank<TestType>::vector;
  vector r(static_cast<Eigen::Index>(group_of.size())), gammas(static_cast<Eigen::Index>(mixed_groups.size()));
  sparse_features phi(stream.dimension());
  std::size_t parked = 0;
  for (int t = 0; t < 2000; ++t) {
    phi = stream.features();
    stream.advance();
    for (std::size_t g = 0; g < mixed_groups.size(); ++g) gammas[static_cast<Eigen::Index>(g)] = static_cast<TestType>(next_gamma(g, stream.sensors()));
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = static_cast<TestType>(stream.sensors()[i % 4]);
    a.step(phi, stream.features(), r, gammas);
    b.step(phi, stream.features(), r, gammas);
    parked += a.parked_features();
    REQUIRE(b.parked_features() == 0);
  }
  INFO("mean parked features " << static_cast<double>(parked) / 2000.0 << " of " << stream.active_count());
  CHECK(parked > 2000 * stream.active_count() / 2);
  const double tolerance_here = tolerance<TestType>::relative;
  for (Eigen::Index i = 0; i < r.size(); ++i)
    CHECK(a.predictions()[i] == Approx(b.predictions()[i]).epsilon(tolerance_here).margin(tolerance_here));
  for (std::size_t i = 0; i < group_of.size(); ++i) {
    const vector wa = a.weights(i), wb = b.weights(i);
    CHECK((wa - wb).cwiseAbs().maxCoeff() <= tolerance_here * std::max<double>(1.0, wb.cwiseAbs().maxCoeff()));
  }
  // predict() and weights() see through the parked columns' offset.
  const vector direct = a.predict(stream.features());
  for (std::size_t i = 0; i < group_of.size(); ++i) {
    const vector w = a.weights(i);
    double sum = 0.0;
    for (auto j : stream.features()) sum += static_cast<double>(w[static_cast<Eigen::Index>(j)]);
    CHECK(direct[static_cast<Eigen::Index>(i)] == Approx(sum).epsilon(tolerance_here).margin(tolerance_here));
  }
}

TEMPLATE_TEST_CASE("a constant gamma = 0 group is updated eagerly by the change-following TD(lambda) step",
                   "[learner_bank]", float, double) {
  // With γ = 0 the trace is φ_t and δ = r − φ_tᵀθ: the step keeps no lazy trace for the group (no epoch,
  // no fold), learns what the full pass learns, and keeps e_t itself as the group's trace.
  smooth_stream stream(5);
  const td_lambda params{0.1 / 17.0};
  const std::vector<trace_group> cut = {trace_group::constant(0.0, 0.9)};
  const std::vector<std::size_t> group_of(5, 0);
  learner_bank<TestType> a(stream.dimension(), cut, group_of, params, following(true)),
      b(stream.dimension(), cut, group_of, params, following(false));
  using vector = typename learner_bank<TestType>::vector;
  vector r(5);
  sparse_features phi(stream.dimension());
  for (int t = 0; t < 1500; ++t) {
    if (t % 97 == 96) stream.advance();  // now and then φ_t is not the last φ_{t+1}
    phi = stream.features();
    stream.advance();
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = static_cast<TestType>(stream.sensors()[i % 4]);
    a.step(phi, stream.features(), r);
    b.step(phi, stream.features(), r);
    REQUIRE(a.last_step_work().visit_folds == 0);
    REQUIRE(a.last_step_work().background_folds == 0);
    REQUIRE(a.trace_scale(0) == 1.0);
    REQUIRE(a.trace_support(0) == phi.active_count());
    for (auto j : phi) REQUIRE(a.trace(0)[j] == 1.0);
    for (Eigen::Index i = 0; i < r.size(); ++i)
      REQUIRE(a.predictions()[i] == Approx(b.predictions()[i]).epsilon(tolerance<TestType>::relative).margin(1e-6));
  }
  CHECK(b.last_step_work().visit_folds > 0);  // the full pass keeps the group's trace lazily: it folds
  for (std::size_t i = 0; i < group_of.size(); ++i)
    CHECK((a.weights(i) - b.weights(i)).cwiseAbs().maxCoeff() <= 1e-5);
}

TEMPLATE_TEST_CASE("a state whose gamma = 0 group is lazy is folded in when a change-following bank restores it",
                   "[learner_bank]", float, double) {
  // The full pass keeps every group's trace lazily; a change-following TD(λ) bank of the same configuration
  // updates a γ = 0 group eagerly, so it folds that group's lazy part in on restore and learns on the same.
  smooth_stream stream(6);
  const td_lambda params{0.1 / 17.0};
  const std::vector<std::size_t> group_of = {0, 1, 2, 3, 0, 2};
  learner_bank<TestType> lazy(stream.dimension(), mixed_groups, group_of, params, following(false)),
      eager(stream.dimension(), mixed_groups, group_of, params, following(true));
  using vector = typename learner_bank<TestType>::vector;
  vector r(static_cast<Eigen::Index>(group_of.size())), gammas(static_cast<Eigen::Index>(mixed_groups.size()));
  sparse_features phi(stream.dimension());
  const auto step = [&](learner_bank<TestType>& bank, bool advance) {
    phi = stream.features();
    if (advance) stream.advance();
    for (std::size_t g = 0; g < mixed_groups.size(); ++g)
      gammas[static_cast<Eigen::Index>(g)] = static_cast<TestType>(next_gamma(g, stream.sensors()));
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = static_cast<TestType>(stream.sensors()[i % 4]);
    bank.step(phi, stream.features(), r, gammas);
  };
  for (int t = 0; t < 300; ++t) step(lazy, true);
  const vector before = lazy.predict(stream.features());
  eager.restore_state(lazy.save_state());
  CHECK(eager.predict(stream.features()).isApprox(before, static_cast<TestType>(1e-5)));
  for (int t = 0; t < 500; ++t) {
    const auto at = stream;
    step(lazy, true);
    stream = at;
    step(eager, true);
    for (Eigen::Index i = 0; i < r.size(); ++i)
      REQUIRE(eager.predictions()[i] ==
              Approx(lazy.predictions()[i]).epsilon(tolerance<TestType>::relative).margin(tolerance<TestType>::relative));
  }
}

TEST_CASE("the change-following step visits the columns that change, the full pass every active one",
          "[learner_bank]") {
  // φ of 40 features out of 400; every step the first k of them are replaced by features not active before.
  const std::size_t n = 400, active = 40;
  std::vector<nexting::feature_index> current(active);
  for (std::size_t k = 0; k < active; ++k) current[k] = static_cast<nexting::feature_index>(k);
  nexting::feature_index next_new = active;
  const auto features = [&] { return sparse_features(n, current.begin(), current.end()); };
  const td_lambda params{0.1 / static_cast<double>(active)};
  learner_bank<float> a(n, 6, trace_group::constant(0.9, 0.9), params, following(true)),
      b(n, 6, trace_group::constant(0.9, 0.9), params, following(false));
  const Eigen::VectorXf r = Eigen::VectorXf::Constant(6, 0.5f);
  a.step(features(), features(), r);  // from then on, the features of φ are parked
  b.step(features(), features(), r);
  for (std::size_t changes : {0u, 3u, 3u, 10u, 0u, 1u}) {
    const sparse_features phi = features();
    for (std::size_t k = 0; k < changes; ++k) current[k] = next_new++;
    const sparse_features phi_next = features();
    for (int repeat = 0; repeat < 3; ++repeat) {  // the same transition three times: then φ_t = φ_{t+1}
      const sparse_features& from = repeat == 0 ? phi : phi_next;
      a.step(from, phi_next, r);
      b.step(from, phi_next, r);
      const std::size_t changed = repeat == 0 ? changes : 0;
      INFO(changes << " features change, repeat " << repeat);
      CHECK(b.last_step_work().visited_columns == active + changed);
      CHECK(a.last_step_work().visited_columns == 2 * changed);  // those that leave and those that enter
    }
  }
  CHECK(a.predictions().isApprox(b.predictions(), 1e-4f));
}

TEMPLATE_TEST_CASE("the results do not depend on the block size or the threads", "[learner_bank][threads]", float,
                   double) {
  smooth_stream stream(4);
  const td_lambda params{0.1 / 17.0};
  bank_options options;
  options.rebase_every = 50;
  std::vector<std::size_t> group_of(200);
  for (std::size_t i = 0; i < group_of.size(); ++i) group_of[i] = (i * 5) % mixed_groups.size();
  learner_bank<TestType> whole(stream.dimension(), mixed_groups, group_of, params, options),
      blocked(stream.dimension(), mixed_groups, group_of, params, options);
  blocked.set_block_slots(16);  // 13 blocks, cutting every trace group
  if (learner_bank<TestType>::max_threads() > 1) blocked.set_threads(3);
  using vector = typename learner_bank<TestType>::vector;
  vector r(static_cast<Eigen::Index>(group_of.size())), gammas(static_cast<Eigen::Index>(mixed_groups.size()));
  sparse_features phi(stream.dimension());
  for (int t = 0; t < 600; ++t) {
    phi = stream.features();
    stream.advance();
    for (std::size_t g = 0; g < mixed_groups.size(); ++g)
      gammas[static_cast<Eigen::Index>(g)] = static_cast<TestType>(next_gamma(g, stream.sensors()));
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = static_cast<TestType>(stream.sensors()[i % 4] * (1 + i % 3));
    whole.step(phi, stream.features(), r, gammas);
    blocked.step(phi, stream.features(), r, gammas);
    REQUIRE(whole.predictions() == blocked.predictions());
    REQUIRE(whole.td_errors() == blocked.td_errors());
  }
  CHECK(whole.save_state() == blocked.save_state());
  CHECK_THROWS_WITH(blocked.set_block_slots(24), Catch::Contains("multiple of 16"));
}

TEMPLATE_TEST_CASE("learner_bank stays exact for any renormalisation threshold", "[learner_bank][reference]", float,
                   double) {
  bank_options options;
  // Rounding grows about as 1/renormalise_below; these are the thresholds each precision supports.
  const std::vector<double> thresholds =
      std::is_same_v<TestType, float> ? std::vector<double>{0.5, 0.05, 0.01} : std::vector<double>{0.5, 1e-4, 1e-6};
  for (double threshold : thresholds) {
    options.renormalise_below = threshold;
    const comparison c = compare_with_reference<TestType>(2000, options, 7);
    INFO("renormalise_below " << threshold << ": predictions " << c.predictions << ", weights " << c.weights);
    CHECK(c.predictions <= tolerance<TestType>::relative);
    CHECK(c.weights <= tolerance<TestType>::relative);
  }
}

TEMPLATE_TEST_CASE("the threaded learner_bank equals the textbook TD(lambda)", "[learner_bank][reference][threads]",
                   float, double) {
  if (learner_bank<TestType>::max_threads() == 1) {
    WARN("this build has no OpenMP: only one thread to test");
    return;
  }
  for (std::size_t threads : {2u, 3u}) {  // 168 GVFs: uneven ranges that cut trace groups
    const comparison c = compare_with_reference<TestType>(5000, bank_options{}, 3, threads, 8);
    INFO(threads << " threads: predictions " << c.predictions << ", weights " << c.weights);
    CHECK(c.predictions <= tolerance<TestType>::relative);
    CHECK(c.weights <= tolerance<TestType>::relative);
  }
}

TEMPLATE_TEST_CASE("learner_bank::synchronise makes the stored state the true weights and traces",
                   "[learner_bank][reference]", float, double) {
  // Synchronising every 7 steps (and checking the stored matrix and traces each time) changes nothing
  // beyond rounding: the learning still equals the textbook TD(λ).
  const comparison c = compare_with_reference<TestType>(1500, bank_options{}, 11, 1, 1, 7);
  INFO("predictions " << c.predictions << ", weights " << c.weights << ", traces " << c.synchronised_traces);
  CHECK(c.predictions <= tolerance<TestType>::relative);
  CHECK(c.weights <= tolerance<TestType>::relative);
  CHECK(c.synchronised_traces <= 1e-12);
}

TEST_CASE("learner_bank keeps one trace per group, however many GVFs", "[learner_bank]") {
  learner_bank<float> bank(50, {trace_group::constant(0.9, 0.9), trace_group::constant(0.0, 0.9)},
                           std::vector<std::size_t>{0, 1, 0, 1, 0, 0}, td_lambda{});
  CHECK(bank.size() == 6);
  CHECK(bank.group_count() == 2);
  CHECK(bank.group_of(1) == 1);
  CHECK(bank.group_of(4) == 0);
  const sparse_features phi(50, {1, 2, 3}), phi_next(50, {2, 3, 4});
  bank.step(phi, phi_next, Eigen::VectorXf::Ones(6));
  bank.step(phi_next, phi, Eigen::VectorXf::Ones(6));
  CHECK(bank.trace_support(0) == 4);  // features 1..4 all carry a trace
  CHECK(bank.trace_support(1) == 3);  // γ = 0: only the last φ_t
}

TEMPLATE_TEST_CASE("learner_bank API: predictions, weights, predict and reset", "[learner_bank]", float, double) {
  using vector = typename learner_bank<TestType>::vector;
  learner_bank<TestType> bank(10, 2, trace_group::constant(0.5, 0.8), td_lambda{0.25});
  const sparse_features a(10, {0, 1}), b(10, {1, 2});
  vector r(2);
  r << 1, 2;
  bank.step(a, b, r);
  // First step from θ = 0: δ = r, e = φ_a, so θ = α r φ_a and v(b) = α r (feature 1 is shared).
  CHECK(bank.td_errors()[0] == Approx(1.0));
  CHECK(bank.td_errors()[1] == Approx(2.0));
  CHECK(bank.predictions()[0] == Approx(0.25));
  CHECK(bank.predictions()[1] == Approx(0.5));
  const vector w = bank.weights(1);
  CHECK(w[0] == Approx(0.5));
  CHECK(w[1] == Approx(0.5));
  CHECK(w[2] == Approx(0.0).margin(1e-12));
  CHECK(bank.predict(a)[1] == Approx(1.0));
  CHECK(bank.predict(b)[1] == Approx(bank.predictions()[1]));
  CHECK(bank.steps() == 1);
  bank.reset();
  CHECK(bank.steps() == 0);
  CHECK(bank.weights(1).cwiseAbs().maxCoeff() == 0);
  CHECK(bank.predict(a).cwiseAbs().maxCoeff() == 0);
}

namespace {

// Two banks that have seen the same stream; a rejected call on one must leave it identical to the other.
struct twin_banks {
  static constexpr std::size_t n = 20, p = 3;
  learner_bank<double> bank, twin;
  sparse_features phi{n, {0, 5, 9}}, phi_next{n, {1, 5, 10}};
  Eigen::VectorXd r = Eigen::VectorXd::Constant(p, 0.5), gammas = Eigen::VectorXd::Constant(2, 0.9);

  twin_banks()
      : bank(n, groups(), {0, 1, 1}, td_lambda{0.1}), twin(n, groups(), {0, 1, 1}, td_lambda{0.1}) {
    for (int k = 0; k < 3; ++k) {
      bank.step(phi, phi_next, r, gammas);
      twin.step(phi, phi_next, r, gammas);
      std::swap(phi, phi_next);
    }
  }
  static std::vector<trace_group> groups() {
    return {trace_group::constant(0.9, 0.9), trace_group::state_dependent(0.9)};
  }
  void require_identical() {
    for (std::size_t i = 0; i < p; ++i) REQUIRE(bank.weights(i) == twin.weights(i));
    REQUIRE(bank.predictions() == twin.predictions());
    REQUIRE(bank.td_errors() == twin.td_errors());
    REQUIRE(bank.steps() == twin.steps());
    // The traces too: the next step must agree bit for bit.
    bank.step(phi, phi_next, r, gammas);
    twin.step(phi, phi_next, r, gammas);
    REQUIRE(bank.predictions() == twin.predictions());
    for (std::size_t i = 0; i < p; ++i) REQUIRE(bank.weights(i) == twin.weights(i));
  }
};

}  // namespace

TEST_CASE("learner_bank rejects bad input and is left unchanged", "[learner_bank][errors]") {
  twin_banks t;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();

  SECTION("a cumulant vector of the wrong size") {
    const Eigen::VectorXd short_r = Eigen::VectorXd::Zero(2);
    CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, short_r, t.gammas),
                      Catch::Contains("got 2 cumulants, expected one per GVF (3)"));
  }
  SECTION("a feature vector of the wrong dimension") {
    const sparse_features wide(t.n + 1, {0, t.n});
    CHECK_THROWS_WITH(t.bank.step(t.phi, wide, t.r, t.gammas), Catch::Contains("phi_{t+1} has dimension 21"));
    CHECK_THROWS_WITH(t.bank.predict(wide), Catch::Contains("phi has dimension 21"));
  }
  SECTION("a feature index >= n") {
    CHECK_THROWS_WITH(sparse_features(t.n, {3, 20}), Catch::Contains("feature index 20 at position 1 is out of range"));
  }
  SECTION("a non-finite cumulant") {
    Eigen::VectorXd bad = t.r;
    bad[2] = nan;
    CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, bad, t.gammas), Catch::Contains("cumulant of GVF 2 is not finite"));
    bad[2] = -inf;
    CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, bad, t.gammas), Catch::Contains("cumulant of GVF 2 is not finite"));
  }
  SECTION("a non-finite or out-of-range gamma") {
    for (double gamma : {nan, inf, -0.1, 1.5}) {
      Eigen::VectorXd bad = t.gammas;
      bad[1] = gamma;
      CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, t.r, bad), Catch::Contains("gamma_{t+1} of trace group 1"));
    }
    Eigen::VectorXd wrong_constant = t.gammas;
    wrong_constant[0] = 0.5;
    CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, t.r, wrong_constant),
                      Catch::Contains("trace group 0 has constant gamma 0.9"));
    CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, t.r), Catch::Contains("trace group 1 has a state-dependent gamma"));
    CHECK_THROWS_WITH(t.bank.step(t.phi, t.phi_next, t.r, Eigen::VectorXd::Constant(3, 0.9)),
                      Catch::Contains("got 3 values of gamma_{t+1}"));
  }
  t.require_identical();
}

TEST_CASE("learner_bank rejects impossible parameters", "[learner_bank][errors]") {
  const auto make = [](double gamma, double lambda, double alpha) {
    return learner_bank<float>(10, 2, trace_group::constant(gamma, lambda), td_lambda{alpha});
  };
  CHECK_NOTHROW(make(1.0, 1.0, 1e-3));
  CHECK_THROWS_WITH(make(1.01, 0.9, 0.1), Catch::Contains("trace_group: gamma must be a finite number in [0, 1]"));
  CHECK_THROWS_WITH(make(-0.5, 0.9, 0.1), Catch::Contains("gamma"));
  CHECK_THROWS_WITH(make(std::nan(""), 0.9, 0.1), Catch::Contains("gamma"));
  CHECK_THROWS_WITH(make(0.9, 1.5, 0.1), Catch::Contains("trace_group: lambda must be a finite number in [0, 1]"));
  CHECK_THROWS_WITH(make(0.9, -1.0, 0.1), Catch::Contains("lambda"));
  CHECK_THROWS_WITH(make(0.9, 0.9, 0.0), Catch::Contains("td_lambda: alpha must be finite and > 0, got 0"));
  CHECK_THROWS_WITH(make(0.9, 0.9, -0.1), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(make(0.9, 0.9, std::numeric_limits<double>::infinity()), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(learner_bank<float>(0, 2, trace_group::constant(0.9, 0.9), td_lambda{}),
                    Catch::Contains("feature dimension"));
  CHECK_THROWS_WITH(learner_bank<float>(10, 0, trace_group::constant(0.9, 0.9), td_lambda{}),
                    Catch::Contains("at least one GVF"));
  CHECK_THROWS_WITH(learner_bank<float>(10, {trace_group::constant(0.9, 0.9)}, {0, 1}, td_lambda{}),
                    Catch::Contains("GVF 1 names trace group 1 but there are only 1"));
}

TEMPLATE_TEST_CASE("the divergence guard reports the first GVF that stops being finite", "[learner_bank][errors]",
                   float, double) {
  // α |φ|² = 1.5 × 10 ≫ 2: TD(0) on GVF 1 (cumulant 1) grows by about ×14 a step until it overflows;
  // GVF 0's cumulant is 0, so its weights stay 0.
  const std::size_t n = 40;
  td_lambda params;
  params.alpha = 1.5;
  sparse_features phi(n), phi_next(n);
  typename learner_bank<TestType>::vector r(2);
  r << 0, 1;
  const auto run = [&](learner_bank<TestType>& bank, std::size_t steps) {
    for (std::size_t t = 0; t < steps; ++t) {
      phi.clear();
      phi_next.clear();
      for (std::size_t j = 0; j < 10; ++j) {
        phi.push_back((t + j) % n);
        phi_next.push_back((t + 1 + j) % n);
      }
      bank.step(phi, phi_next, r);
    }
  };
  learner_bank<TestType> guarded(n, 2, trace_group::constant(0.9, 0.0), params);
  bool thrown = false;
  try {
    run(guarded, 2000);
  } catch (const nexting::divergence_error& e) {
    thrown = true;
    CHECK(e.gvf() == 1);
    CHECK(e.step() == guarded.steps() - 1);
    CHECK_THAT(e.what(), Catch::Contains("GVF 1 diverged at step " + std::to_string(e.step())));
    CHECK(guarded.steps() < 2000);
    CHECK(std::isfinite(guarded.predictions()[0]));
    CHECK_FALSE((std::isfinite(guarded.predictions()[1]) && std::isfinite(guarded.td_errors()[1])));
  }
  CHECK(thrown);

  bank_options unguarded_options;
  unguarded_options.check_divergence = false;  // without the guard the same run goes on silently with inf or NaN
  learner_bank<TestType> unguarded(n, 2, trace_group::constant(0.9, 0.0), params, unguarded_options);
  CHECK_NOTHROW(run(unguarded, 2000));
  CHECK_FALSE(std::isfinite(unguarded.predictions()[1]));
}

TEMPLATE_TEST_CASE("restore_state copies into the bank's own buffers: their addresses never change",
                   "[learner_bank][checkpoint]", float, double) {
  // Python's numpy views point into these buffers; a restore that reallocated them left the views on
  // freed memory (issue 11, defect 1).
  smooth_stream stream(5);
  learner_bank<TestType> bank(stream.dimension(), {trace_group::constant(0.9, 0.9), trace_group::constant(0.0, 0.5)},
                              {0, 1, 0}, td_lambda{0.05});
  using vector = typename learner_bank<TestType>::vector;
  const vector r = vector::Constant(3, 0.5);
  const auto run = [&](int steps) {
    for (int t = 0; t < steps; ++t) {
      const sparse_features phi = stream.features();
      stream.advance();
      bank.step(phi, stream.features(), r);
    }
  };
  run(30);
  const std::string state = bank.save_state();
  const vector predictions = bank.predictions();
  const auto weights = bank.stored_weights();
  const std::vector<double> trace = bank.trace(0);
  const void* addresses[] = {bank.stored_weights().data(), bank.predictions().data(), bank.td_errors().data(),
                             bank.trace(0).data(), bank.trace(1).data()};
  run(30);
  bank.restore_state(state);
  const void* after[] = {bank.stored_weights().data(), bank.predictions().data(), bank.td_errors().data(),
                         bank.trace(0).data(), bank.trace(1).data()};
  for (int k = 0; k < 5; ++k) CHECK(after[k] == addresses[k]);
  CHECK(bank.predictions() == predictions);
  CHECK(bank.stored_weights() == weights);
  CHECK(bank.trace(0) == trace);
  CHECK(bank.steps() == 30);
  bank.reset();
  CHECK(bank.stored_weights().data() == addresses[0]);
}

TEST_CASE("learner_bank accessors name an out-of-range index with invalid_input", "[learner_bank][errors]") {
  learner_bank<float> bank(10, {trace_group::constant(0.9, 0.9)}, {0, 0}, td_lambda{0.1});
  CHECK_THROWS_MATCHES(bank.trace(1), nexting::invalid_input, Catch::Message("learner_bank: trace group 1 is out of range for 1 trace groups"));
  CHECK_THROWS_AS(bank.trace_scale(1), nexting::invalid_input);
  CHECK_THROWS_AS(bank.group(1), nexting::invalid_input);
  CHECK_THROWS_AS(bank.trace_support(7), nexting::invalid_input);
  CHECK_THROWS_MATCHES(bank.group_of(2), nexting::invalid_input, Catch::Message("learner_bank: GVF index 2 is out of range for 2 GVFs"));
  CHECK_THROWS_AS(bank.weights(2), nexting::invalid_input);
  CHECK_THROWS_AS(bank.storage_slot(2), nexting::invalid_input);
}
