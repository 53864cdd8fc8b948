#include "nexting/pipeline/pipeline.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "nexting/features/tile_coder.hpp"
#include "nexting/gvf/horde.hpp"
#include "nexting/learn/gtd_lambda.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "reference_td_lambda.hpp"

using namespace nexting;

namespace {

/// γ_{t+1} from the last column of the row: a signal the questions read and the coder does not tile.
struct column_gamma {
  std::size_t column;
  double operator()(const observation& next) const { return next.sensor(column); }
};

using sensor_q = gvf<sensor_cumulant>;
using scaled_q = gvf<scaled_sensor_cumulant>;
using feature_q = gvf<feature_cumulant, state_gamma<column_gamma>>;
using test_horde = horde<sensor_q, scaled_q, feature_q>;

// Three tiled readings in [-2, 2] plus one γ column in [0, 1], the last one untiled.
constexpr std::size_t tiled = 3, width = 4;

tile_coder make_coder() {
  return tile_coder(std::vector<input_range>(tiled, input_range{-2.0, 2.0}),
                            {tiling_spec::strip(5, 3, {0, 1, 2}), tiling_spec::joint(3, 2, {{0, 1}, {1, 2}})},
                            tile_coder_options{7, true, 0});
}

test_horde make_questions(std::size_t n) {
  test_horde h(width, n);
  for (double gamma : {0.0, 0.9}) {
    h.add(sensor_q{{0}, {gamma}, 0.8});
    h.add(scaled_q{{2}, {gamma}, 0.8});
  }
  h.add(feature_q{{5}, {"column 3", {3}}, 0.5});
  h.add(sensor_q{{3}, {0.5}, 0.0});  // predicts the untiled column
  return h;
}

td_lambda params() { return td_lambda{0.05}; }

/// A bank for the questions made apart from a pipeline, as by a caller that lends or adopts its own.
template <class Scalar = double, class Questions, class Learner>
learner_bank<Scalar, Learner> bank_for(const Questions& questions, Learner params) {
  return learner_bank<Scalar, Learner>(questions.feature_dimension(), questions.trace_groups(), questions.group_of(),
                                       params);
}

/// Rows of a drifting stream; readings sometimes leave [-2, 2] (clamped), the γ column stays in [0, 1].
std::vector<Eigen::VectorXd> stream(std::size_t rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(width);
  for (std::size_t t = 0; t < rows; ++t) {
    for (std::size_t k = 0; k < tiled; ++k) x[k] = 0.9 * x[k] + noise(rng);
    x[3] = t % 9 == 0 ? 0.0 : 0.7;
    out.push_back(x);
  }
  return out;
}

using test_pipeline = pipeline<tile_coder, test_horde, learner_bank<double>>;

test_pipeline make_pipeline() {
  tile_coder coder = make_coder();
  return test_pipeline(coder, make_questions(coder.dimension()), params());
}

}  // namespace

TEST_CASE("the pipeline is the hand-wired loop: coder, questions, bank, bit for bit", "[pipeline]") {
  const auto rows = stream(400, 1);
  test_pipeline p = make_pipeline();

  tile_coder coder = make_coder();
  const test_horde questions = make_questions(coder.dimension());
  learner_bank<double> bank = bank_for(questions, params());
  sparse_features phi, phi_next;
  Eigen::VectorXd r, gammas, scaled = Eigen::VectorXd::Constant(width, std::nan(""));

  p.start(rows[0]);
  coder.encode(rows[0].head(tiled), phi);
  for (std::size_t t = 1; t < rows.size(); ++t) {
    p.step(rows[t]);
    coder.encode(rows[t].head(tiled), phi_next);
    scaled.head(tiled) = coder.scaled();
    questions.evaluate(observation{rows[t], scaled, phi_next}, r, gammas);
    bank.step(phi, phi_next, r, gammas);
    std::swap(phi, phi_next);
    REQUIRE(p.features() == phi);
    REQUIRE(p.previous_features() == phi_next);
    REQUIRE(p.cumulants() == r);
    REQUIRE(p.next_gammas() == gammas);
    REQUIRE(p.predictions() == bank.predictions());
  }
  CHECK(p.steps() == rows.size() - 1);
  CHECK(p.coder().clamp_counts() == coder.clamp_counts());
  CHECK(p.coder().clamp_counts()[0] > 0);  // the stream does leave the range
  CHECK(std::isnan(p.scaled()[3]));        // the untiled column has no scaled form
  for (std::size_t i = 0; i < bank.size(); ++i) CHECK(p.learner().weights(i) == bank.weights(i));
}

TEST_CASE("the pipeline's predictions are those of the textbook TD(lambda) of its questions", "[pipeline]") {
  // The reference has one dense trace per GVF; its γ_{t+1} per GVF comes from the pipeline's groups.
  const auto rows = stream(300, 2);
  test_pipeline p = make_pipeline();
  const std::size_t gvfs = p.learner().size();
  std::vector<double> lambdas;
  for (std::size_t i = 0; i < gvfs; ++i) lambdas.push_back(p.learner().group(p.learner().group_of(i)).lambda);
  testing::reference_td_lambda reference(p.coder().dimension(), lambdas, params().alpha);
  p.start(rows[0]);
  double worst = 0.0;
  for (std::size_t t = 1; t < rows.size(); ++t) {
    const sparse_features phi = p.features();
    p.step(rows[t]);
    std::vector<double> r(gvfs), gamma(gvfs);
    for (std::size_t i = 0; i < gvfs; ++i) {
      r[i] = p.cumulants()[static_cast<Eigen::Index>(i)];
      gamma[i] = p.next_gammas()[static_cast<Eigen::Index>(p.learner().group_of(i))];
    }
    reference.step(phi, p.features(), r, gamma);
    for (std::size_t i = 0; i < gvfs; ++i)
      worst = std::max(worst, std::abs(reference.predictions()[i] - p.predictions()[static_cast<Eigen::Index>(i)]));
  }
  CHECK(worst < 1e-10);
}

TEST_CASE("bad input to the pipeline is refused and leaves it unchanged", "[pipeline][errors]") {
  const auto rows = stream(50, 4);
  test_pipeline p = make_pipeline();
  CHECK_THROWS_WITH(p.step(rows[0]), Catch::Contains("call start(x_0)"));
  CHECK_THROWS_WITH(p.start(Eigen::VectorXd::Zero(3)), Catch::Contains("x_0 has 3 readings, expected 4"));
  CHECK_FALSE(p.started());
  p.start(rows[0]);
  for (std::size_t t = 1; t < 20; ++t) p.step(rows[t]);
  const std::string before = p.save_state();

  Eigen::VectorXd bad = rows[20];
  bad[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(p.step(bad), Catch::Contains("reading 1 of x_{t+1} is not finite (nan)"));
  bad = rows[20];
  bad[0] = 99.0;                    // clamped by the coder: counted only by a step that is taken
  bad[3] = 1.5;                     // a γ outside [0, 1]
  CHECK_THROWS_WITH(p.step(bad), Catch::Contains("returned 1.5; it must be in [0, 1]"));
  CHECK_THROWS_WITH(p.step(Eigen::VectorXd::Zero(5)), Catch::Contains("has 5 readings, expected 4"));
  CHECK(p.save_state() == before);  // weights, traces, φ, scaled readings and clamp counts
  p.step(rows[20]);                 // and it goes on
  CHECK(p.steps() == 20);
}

TEST_CASE("parts that do not fit are refused when the pipeline is made", "[pipeline][errors]") {
  tile_coder coder = make_coder();
  CHECK_THROWS_WITH(test_pipeline(coder, make_questions(coder.dimension() + 1), params()),
                    Catch::Contains("over " + std::to_string(coder.dimension() + 1) + " features but the coder makes"));
  CHECK_THROWS_WITH(test_pipeline(coder, test_horde(2, coder.dimension()), params()),
                    Catch::Contains("the questions see 2 readings but the coder tiles 3"));
  CHECK_THROWS_WITH(test_pipeline(coder, test_horde(width, coder.dimension()), params()),
                    Catch::Contains("the questions are empty"));
  CHECK_THROWS_WITH(test_pipeline(coder, make_questions(coder.dimension()), td_lambda{-1.0}),
                    Catch::Contains("alpha must be finite and > 0"));
}

TEST_CASE("a pipeline restored from its state goes on bit for bit; a bad state changes nothing", "[pipeline][io]") {
  const auto rows = stream(120, 5);
  test_pipeline a = make_pipeline();
  a.start(rows[0]);
  for (std::size_t t = 1; t < 60; ++t) a.step(rows[t]);
  const std::string state = a.save_state();

  test_pipeline b = make_pipeline();
  b.restore_state(state);
  CHECK(b.started());
  CHECK(b.coder().clamp_counts() == a.coder().clamp_counts());
  for (std::size_t t = 60; t < rows.size(); ++t) {
    a.step(rows[t]);
    b.step(rows[t]);
  }
  CHECK(a.predictions() == b.predictions());
  CHECK(a.save_state() == b.save_state());

  test_pipeline c = make_pipeline();
  const std::string fresh = c.save_state();
  CHECK_THROWS_AS(c.restore_state(state.substr(0, state.size() - 3)), invalid_input);
  tile_coder other(std::vector<input_range>(tiled, input_range{-2.0, 2.0}), {tiling_spec::strip(4, 3, {0, 1, 2})});
  test_pipeline d(other, make_questions(other.dimension()), params());
  CHECK_THROWS_AS(d.restore_state(state), invalid_input);  // another coder's φ and bank
  CHECK(c.save_state() == fresh);

  // The same sizes, so the bank's own configuration agrees: the coder's seed, or one question, differs.
  const tile_coder base = make_coder();
  tile_coder reseeded(base.ranges(), base.layout(), tile_coder_options{8, true, 0});
  test_pipeline e(reseeded, make_questions(reseeded.dimension()), params());
  const std::string e_fresh = e.save_state();
  CHECK_THROWS_WITH(e.restore_state(state), Catch::Contains("saved by a pipeline with another coder"));
  CHECK(e.save_state() == e_fresh);
  test_horde other_questions(width, base.dimension());
  for (double gamma : {0.0, 0.9}) {
    other_questions.add(sensor_q{{1}, {gamma}, 0.8});  // sensor 1 instead of 0
    other_questions.add(scaled_q{{2}, {gamma}, 0.8});
  }
  other_questions.add(feature_q{{5}, {"column 3", {3}}, 0.5});
  other_questions.add(sensor_q{{3}, {0.5}, 0.0});
  test_pipeline f(make_coder(), other_questions, params());
  CHECK_THROWS_WITH(f.restore_state(state), Catch::Contains("saved by a pipeline with other questions"));
}

TEST_CASE("a diverging step is taken, reported, and reset() starts over", "[pipeline][errors]") {
  tile_coder coder = make_coder();
  test_horde h(width, coder.dimension());
  h.add(sensor_q{{0}, {0.99}, 0.9});
  test_pipeline p(coder, h, td_lambda{50.0});  // far too large a step size
  const auto rows = stream(200, 6);
  p.start(rows[0]);
  bool diverged = false;
  for (std::size_t t = 1; t < rows.size() && !diverged; ++t) {
    try {
      p.step(rows[t]);
    } catch (const divergence_error&) {
      diverged = true;
      CHECK(p.features().active_count() == coder.active_count());
    }
  }
  REQUIRE(diverged);
  p.reset();
  CHECK_FALSE(p.started());
  CHECK(p.steps() == 0);
  p.start(rows[0]);
  p.step(rows[1]);
  CHECK(p.predictions().allFinite());
}

TEST_CASE("a pipeline over features computed elsewhere and a learner it adopts", "[pipeline]") {
  // The questions that do not read scaled readings, learned with φ given: the same as the encoding pipeline.
  tile_coder coder = make_coder();
  test_horde h(width, coder.dimension());
  h.add(sensor_q{{0}, {0.9}, 0.8});
  h.add(feature_q{{5}, {"column 3", {3}}, 0.5});
  const auto rows = stream(200, 7);
  auto encoding = make_pipeline<double>(coder, h, params());
  pipeline<features_given, test_horde, learner_bank<double>> given(features_given(coder.dimension()), h,
                                                                    bank_for(h, params()));
  tile_coder features = make_coder();
  encoding.start(rows[0]);
  given.start(rows[0], features.encode(rows[0].head(tiled)));
  for (std::size_t t = 1; t < rows.size(); ++t) {
    encoding.step(rows[t]);
    given.step(rows[t], features.encode(rows[t].head(tiled)));
  }
  CHECK(given.predictions() == encoding.predictions());
  CHECK(given.scaled() == rows.back());  // no coder: the readings as given are their scaled form
  CHECK_THROWS_WITH(given.step(rows[0]), Catch::Contains("its features are given"));
  CHECK_THROWS_WITH(given.step(rows[0], sparse_features(3)), Catch::Contains("phi_{t+1} has dimension 3"));
  learner_bank<double> back = std::move(given).take_learner();
  CHECK(back.steps() == rows.size() - 1);

  // An adopted learner must fit the questions, and the first difference is named.
  CHECK_THROWS_WITH(test_pipeline(coder, h, learner_bank<double>(coder.dimension(), 3, trace_group::constant(0.9, 0.8), params())),
                    Catch::Contains("it has 3 GVFs, the questions 2"));
  test_horde other(width, coder.dimension());
  other.add(sensor_q{{0}, {0.5}, 0.8});
  other.add(feature_q{{5}, {"column 3", {3}}, 0.5});
  CHECK_THROWS_WITH(test_pipeline(coder, h, bank_for(other, params())), Catch::Contains("its trace group 0"));
  CHECK_THROWS_WITH(test_pipeline(coder, h, learner_bank<double>(coder.dimension() + 1, {trace_group::constant(0.9, 0.8), trace_group::state_dependent(0.5)}, {0, 1}, params())),
                    Catch::Contains("features"));
}

TEST_CASE("a pipeline that borrows its learner steps it where it is", "[pipeline]") {
  // Learner = learner_bank<double>&: the same learning as a pipeline that owns its bank, and the caller's
  // bank is never moved (its buffers keep their addresses, and nothing is left moved-from).
  tile_coder coder = make_coder();
  test_horde h(width, coder.dimension());
  h.add(sensor_q{{0}, {0.9}, 0.8});
  h.add(feature_q{{5}, {"column 3", {3}}, 0.5});
  const auto rows = stream(200, 7);
  auto owning = make_pipeline<double>(coder, h, params());
  learner_bank<double> bank = bank_for(h, params());
  const double* predictions = bank.predictions().data();
  const double* weights = bank.stored_weights().data();
  {
    pipeline<tile_coder, test_horde, learner_bank<double>&> borrowing(coder, h, bank);
    owning.start(rows[0]);
    borrowing.start(rows[0]);
    for (std::size_t t = 1; t < rows.size(); ++t) {
      owning.step(rows[t]);
      borrowing.step(rows[t]);
      CHECK(bank.steps() == t);  // stepped in place, not in a copy
    }
    CHECK(&borrowing.learner() == &bank);
  }
  CHECK(bank.predictions() == owning.predictions());
  CHECK(bank.predictions().data() == predictions);
  CHECK(bank.stored_weights().data() == weights);
  // A bank that does not fit is refused, and is still whole.
  learner_bank<double> other(coder.dimension(), 3, trace_group::constant(0.9, 0.8), params());
  using borrowing_pipeline = pipeline<tile_coder, test_horde, learner_bank<double>&>;
  CHECK_THROWS_WITH(borrowing_pipeline(coder, h, other), Catch::Contains("it has 3 GVFs, the questions 2"));
  CHECK(other.size() == 3);
}

namespace {
// Off-policy questions over the same stream: the behaviour picks one of three actions (μ = 1/2, 1/4, 1/4);
// "first" always takes action 0, "by-reading" prefers action 1 when reading 0 is positive.
double always_first(const observation&, std::size_t a) { return a == 0 ? 1.0 : 0.0; }
double by_reading(const observation& now, std::size_t a) {
  const double p1 = now.sensor(0) > 0 ? 0.8 : 0.2;
  return a == 1 ? p1 : (a == 0 ? 1.0 - p1 : 0.0);
}
using policy_function = double (*)(const observation&, std::size_t);
using off_q = gvf<sensor_cumulant, constant_gamma, target_policy<policy_function>>;
using off_horde = horde<sensor_q, off_q>;

off_horde make_off_policy_questions(std::size_t n) {
  off_horde h(width, n);
  h.add(sensor_q{{0}, {0.9}, 0.8});
  h.add(off_q{{0}, {0.9}, 0.8, {"first", &always_first}});
  h.add(off_q{{1}, {0.5}, 0.8, {"by-reading", &by_reading}});
  h.add(off_q{{2}, {0.5}, 0.8, {"by-reading", &by_reading}});
  return h;
}
}  // namespace

TEST_CASE("an off-policy pipeline weights each trace by rho of its target policy, bit for bit as by hand",
          "[pipeline][policy]") {
  using off_pipeline = pipeline<tile_coder, off_horde, learner_bank<double, gtd_lambda>>;
  tile_coder coder = make_coder();
  const off_horde questions = make_off_policy_questions(coder.dimension());
  off_pipeline p(coder, questions, gtd_lambda(0.05, 0.005));
  learner_bank<double, gtd_lambda> bank = bank_for(questions, gtd_lambda(0.05, 0.005));
  CHECK(p.off_policy());
  const auto rows = stream(400, 3);
  std::mt19937_64 rng(5);
  std::discrete_distribution<std::size_t> behaviour({0.5, 0.25, 0.25});
  const double mu[3] = {0.5, 0.25, 0.25};
  p.start(rows[0]);
  sparse_features phi, phi_next;
  coder.encode(rows[0].head(tiled), phi);
  Eigen::VectorXd r, gammas, rhos, scaled = Eigen::VectorXd::Constant(width, std::nan(""));
  scaled.head(tiled) = coder.scaled();
  Eigen::VectorXd x = rows[0];
  std::size_t cut = 0;
  std::string middle;
  for (std::size_t t = 1; t < rows.size(); ++t) {
    const std::size_t a = behaviour(rng);
    p.step(rows[t], behaviour_action{a, mu[a]});
    questions.evaluate_rhos(observation{x, scaled, phi}, behaviour_action{a, mu[a]}, rhos);  // at s_t
    cut += rhos[1] == 0.0;
    coder.encode(rows[t].head(tiled), phi_next);
    scaled.head(tiled) = coder.scaled();
    questions.evaluate(observation{rows[t], scaled, phi_next}, r, gammas);
    bank.step(phi, phi_next, r, gammas, rhos);
    std::swap(phi, phi_next);
    x = rows[t];
    REQUIRE(p.predictions() == bank.predictions());
    REQUIRE(p.rhos() == rhos);
    if (t == 200) middle = p.save_state();
  }
  CHECK(cut > 100);  // "first" cuts its trace whenever the behaviour takes another action

  // A plain step needs the action; a bad μ or a restored state behave as on-policy ones do.
  const std::string before = p.save_state();
  CHECK_THROWS_WITH(p.step(rows[1]), Catch::Contains("pass the action the behaviour took"));
  CHECK_THROWS_WITH(p.step(rows[1], behaviour_action{0, 0.0}), Catch::Contains("must be in (0, 1]"));
  const auto rhos_before = p.rhos();
  // a μ in (0, 1] so small that ρ = π/μ overflows
  CHECK_THROWS_WITH(p.step(rows[1], behaviour_action{0, 5e-324}), Catch::Contains("too large for double"));
  CHECK(p.save_state() == before);
  CHECK(p.rhos() == rhos_before);
  off_pipeline resumed(make_coder(), questions, gtd_lambda(0.05, 0.005));
  resumed.restore_state(middle);
  off_pipeline again(make_coder(), questions, gtd_lambda(0.05, 0.005));
  again.restore_state(middle);
  std::mt19937_64 replay(9);
  for (std::size_t t = 201; t < rows.size(); ++t) {
    const std::size_t a = behaviour(replay);
    resumed.step(rows[t], behaviour_action{a, mu[a]});
    again.step(rows[t], behaviour_action{a, mu[a]});
  }
  CHECK(resumed.save_state() == again.save_state());
  CHECK(resumed.steps() == rows.size() - 1);
}

TEST_CASE("an off-policy pipeline given rho_t directly learns as one that evaluates its target policies",
          "[pipeline][policy]") {
  using off_pipeline = pipeline<tile_coder, off_horde, learner_bank<double, gtd_lambda>>;
  const off_horde questions = make_off_policy_questions(make_coder().dimension());
  off_pipeline evaluating(make_coder(), questions, gtd_lambda(0.05, 0.005));
  off_pipeline given(make_coder(), questions, gtd_lambda(0.05, 0.005));
  const auto rows = stream(300, 4);
  std::mt19937_64 rng(6);
  std::discrete_distribution<std::size_t> behaviour({0.5, 0.25, 0.25});
  const double mu[3] = {0.5, 0.25, 0.25};
  evaluating.start(rows[0]);
  given.start(rows[0]);
  for (std::size_t t = 1; t < rows.size(); ++t) {
    const std::size_t a = behaviour(rng);
    evaluating.step(rows[t], behaviour_action{a, mu[a]});
    given.step_with_rhos(rows[t], evaluating.rhos());
    REQUIRE(given.predictions() == evaluating.predictions());
  }
  CHECK(given.save_state() == evaluating.save_state());

  // A bad rho, or the wrong count, is refused with nothing changed.
  const std::string before = given.save_state();
  Eigen::VectorXd rhos = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(questions.trace_groups().size()));
  rhos[1] = -0.5;
  CHECK_THROWS_WITH(given.step_with_rhos(rows[1], rhos), Catch::Contains("rho_t of trace group 1"));
  rhos[1] = std::nan("");
  CHECK_THROWS_WITH(given.step_with_rhos(rows[1], rhos), Catch::Contains("finite"));
  CHECK_THROWS_WITH(given.step_with_rhos(rows[1], Eigen::VectorXd::Ones(1)), Catch::Contains("expected one per trace group"));
  CHECK(given.save_state() == before);
}
