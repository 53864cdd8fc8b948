#include "nexting/eval/learning_curve.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "nexting/learn/learner_bank.hpp"
#include "smooth_stream.hpp"

using nexting::invalid_input;
using nexting::eval::discount;
using nexting::eval::learning_curve;
using nexting::eval::learning_curve_options;
using nexting::eval::return_horizon;
using nexting::eval::signal_range;

namespace {

// Seven GVFs over four discounts: γ = 0, γ = 0.8, γ = 0.9875 (three GVFs, one with a signed range and hence a
// shorter horizon, interleaved in user order) and a state-dependent γ ≤ 0.95 that is sometimes exactly 0.
const std::vector<discount> test_discounts = {discount::constant(0.0), discount::constant(0.8),
                                              discount::constant(0.9875), discount::state_dependent(0.95)};
const std::vector<std::size_t> test_discount_of = {0, 1, 2, 2, 3, 3, 2};
const std::vector<signal_range> test_ranges = {{0, 1}, {0, 1}, {0, 1}, {-2, 3}, {0, 1}, {0, 1}, {0, 1}};
constexpr std::size_t test_p = 7;

// Smooth random signals in [0, 1]: slow sinusoids plus a bounded random walk, as a robot's sensors.
struct smooth_signals {
  std::mt19937_64 rng;
  std::vector<double> walk = std::vector<double>(4, 0.0), value = std::vector<double>(4, 0.5);
  long t = 0;
  explicit smooth_signals(std::uint64_t seed) : rng(seed) {}
  void advance() {
    std::normal_distribution<double> noise(0.0, 0.03);
    ++t;
    for (std::size_t k = 0; k < 4; ++k) {
      walk[k] = 0.97 * walk[k] + noise(rng);
      const double wave =
          0.5 + 0.35 * std::sin(0.013 * static_cast<double>((k + 1) * t) + static_cast<double>(k));
      value[k] = std::min(1.0, std::max(0.0, wave + walk[k]));
    }
  }
};

// One recorded run: everything the offline computation needs, T × P.
struct recorded_run {
  std::vector<std::vector<double>> v, r, gamma;  // [t][i]: v_t, r_{t+1}, γ_{t+1} (as the curve saw them)
};

template <class Scalar>
recorded_run run_online(learning_curve<Scalar>& curve, std::size_t steps, std::uint64_t seed,
                        std::vector<std::vector<double>>* returns = nullptr) {
  using vector = typename learning_curve<Scalar>::vector;
  smooth_signals signals(seed);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  recorded_run run;
  vector v(test_p), r(test_p), gammas(4);
  for (std::size_t t = 0; t < steps; ++t) {
    // v_t: a smooth guess at the scale of the return, with noise.
    for (std::size_t i = 0; i < test_p; ++i) {
      const double scale = 1.0 / (1.0 - test_discounts[test_discount_of[i]].bound);
      v[i] = static_cast<Scalar>(
          scale * (0.5 + 0.3 * std::sin(0.002 * static_cast<double>(t) + static_cast<double>(i))) +
          jitter(rng));
    }
    signals.advance();
    const std::vector<double>& s = signals.value;
    const double state_gamma = s[2] > 0.8 ? 0.0 : (s[3] < 0.3 ? 0.5 : 0.95);
    gammas << static_cast<Scalar>(0.0), static_cast<Scalar>(0.8), static_cast<Scalar>(0.9875),
        static_cast<Scalar>(state_gamma);
    r[0] = static_cast<Scalar>(s[0]);
    r[1] = static_cast<Scalar>(s[1]);
    r[2] = static_cast<Scalar>(s[2]);
    r[3] = static_cast<Scalar>(5.0 * s[3] - 2.0);        // in [−2, 3]
    r[4] = static_cast<Scalar>(s[0] > 0.7 ? 1.0 : 0.0);  // a feature-like {0, 1} cumulant
    r[5] = static_cast<Scalar>(s[1]);
    r[6] = static_cast<Scalar>(s[0]);
    curve.step(v, r, gammas);
    std::vector<double> vt(test_p), rt(test_p), gt(test_p);
    for (std::size_t i = 0; i < test_p; ++i) {
      vt[i] = static_cast<double>(v[i]);
      rt[i] = static_cast<double>(r[i]);
      const discount& d = test_discounts[test_discount_of[i]];
      gt[i] = d.constant_gamma ? *d.constant_gamma : static_cast<double>(gammas[3]);
    }
    run.v.push_back(vt);
    run.r.push_back(rt);
    run.gamma.push_back(gt);
    if (returns)
      returns->push_back(std::vector<double>(curve.returns().data(), curve.returns().data() + test_p));
  }
  return run;
}

// The truncated return of GVF i at time t, by the backward recursion G = r_{t+k+1} + γ_{t+k+1} G over H
// steps.
double offline_return(const recorded_run& run, std::size_t i, std::size_t t, std::size_t h) {
  double g = run.r[t + h - 1][i];
  for (std::size_t k = h - 1; k-- > 0;) g = run.r[t + k][i] + run.gamma[t + k][i] * g;
  return g;
}

struct offline_curve {
  std::vector<std::vector<double>> rmse, normalised;  // [window][i]
};

// The same learning curve from the stored run: windows of W predictions, the rows the online curve finishes
// within `steps` steps (the longest horizon decides).
offline_curve offline(const recorded_run& run, const std::vector<std::size_t>& horizons, std::size_t w) {
  const std::size_t steps = run.v.size();
  std::size_t h_max = 0;
  for (std::size_t h : horizons) h_max = std::max(h_max, h);
  offline_curve out;
  for (std::size_t k = 0; (k + 1) * w + h_max - 1 <= steps; ++k) {
    std::vector<double> rmse(test_p), normalised(test_p);
    for (std::size_t i = 0; i < test_p; ++i) {
      double squares = 0.0, gammas = 0.0;
      for (std::size_t t = k * w; t < (k + 1) * w; ++t) {
        const double e = run.v[t][i] - offline_return(run, i, t, horizons[i]);
        squares += e * e;
        gammas += run.gamma[t][i];
      }
      rmse[i] = std::sqrt(squares / static_cast<double>(w));
      normalised[i] = rmse[i] * (1.0 - gammas / static_cast<double>(w));
    }
    out.rmse.push_back(rmse);
    out.normalised.push_back(normalised);
  }
  return out;
}

bool close(double a, double b, double relative) {
  return std::abs(a - b) <= relative * std::max(1.0, std::abs(b));
}

}  // namespace

TEST_CASE("the horizon rule: the smallest H with gamma^H m/(1-gamma) <= eps range", "[learning_curve]") {
  const signal_range unit{0.0, 1.0};
  CHECK(return_horizon(0.0, unit, 1e-3) == 1);
  CHECK(return_horizon(0.0, {-5.0, 7.0}, 1e-9) == 1);
  CHECK(return_horizon(0.8, unit, 1e-3) == 39);
  CHECK(return_horizon(0.95, unit, 1e-3) == 194);
  CHECK(return_horizon(0.9875, unit, 1e-3) == 898);
  for (double gamma : {0.1, 0.5, 0.8, 0.9, 0.95, 0.9875, 0.999}) {
    const std::size_t h = return_horizon(gamma, unit, 1e-3);
    CHECK(h == static_cast<std::size_t>(std::ceil(std::log(1e-3 * (1.0 - gamma)) / std::log(gamma))));
    for (const signal_range range :
         {unit, signal_range{-2.0, 3.0}, signal_range{0.5, 1.0}, signal_range{0.0, 10.0}}) {
      const std::size_t hr = return_horizon(gamma, range, 1e-3);
      const double bound = range.magnitude() / (1.0 - gamma), allowed = 1e-3 * range.width();
      CHECK(std::pow(gamma, static_cast<double>(hr)) * bound <= allowed);
      if (hr > 1) CHECK(std::pow(gamma, static_cast<double>(hr - 1)) * bound > allowed);
    }
    // Only the ratio of magnitude to width matters: [0, 10] waits as long as [0, 1]; [0.5, 1] longer.
    CHECK(return_horizon(gamma, {0.0, 10.0}, 1e-3) == h);
    CHECK(return_horizon(gamma, {0.5, 1.0}, 1e-3) >= h);
  }
  // A constant cumulant 1 shows the rule at work: the truncated return is within 1e-3 of 1/(1−γ).
  const double gamma = 0.9875;
  const double truncated = (1.0 - std::pow(gamma, 898.0)) / (1.0 - gamma);
  CHECK(std::abs(truncated - 1.0 / (1.0 - gamma)) <= 1e-3);
  CHECK(std::abs((1.0 - std::pow(gamma, 897.0)) / (1.0 - gamma) - 1.0 / (1.0 - gamma)) > 1e-3);

  learning_curve<double> curve(test_discounts, test_discount_of, test_ranges);
  CHECK(curve.horizon(0) == 1);
  CHECK(curve.horizon(1) == 39);
  CHECK(curve.horizon(2) == 898);
  CHECK(curve.horizon(3) == return_horizon(0.9875, {-2.0, 3.0}, 1e-3));
  CHECK(curve.horizon(3) < 898);
  CHECK(curve.horizon(4) == 194);  // the state-dependent γ waits as long as its bound 0.95
  CHECK(curve.max_horizon() == 898);
}

TEMPLATE_TEST_CASE("the online learning curve equals the offline computation", "[learning_curve]", float,
                   double) {
  const std::size_t w = GENERATE(500, 1300, 3000);
  const std::size_t steps = 5000;
  learning_curve_options options;
  options.window = w;
  learning_curve<TestType> curve(test_discounts, test_discount_of, test_ranges, options);
  std::vector<std::vector<double>> returns;
  const recorded_run run = run_online(curve, steps, 11, &returns);
  std::vector<std::size_t> horizons;
  for (std::size_t i = 0; i < test_p; ++i) horizons.push_back(curve.horizon(i));

  // Every step's return equals the backward recursion, to rounding.
  double worst_return = 0.0;
  for (std::size_t t = 0; t < steps; ++t)
    for (std::size_t i = 0; i < test_p; ++i) {
      if (t + 1 < horizons[i]) {
        CHECK(std::isnan(returns[t][i]));
        continue;
      }
      const double expected = offline_return(run, i, t + 1 - horizons[i], horizons[i]);
      worst_return =
          std::max(worst_return, std::abs(returns[t][i] - expected) / std::max(1.0, std::abs(expected)));
    }
  CHECK(worst_return < 1e-12);
  // γ = 0: the return is the next cumulant, exactly.
  CHECK(curve.returns()[0] == run.r[steps - 1][0]);

  const offline_curve expected = offline(run, horizons, w);
  REQUIRE(curve.window_count() == expected.rmse.size());
  REQUIRE(curve.window_count() == (steps - curve.max_horizon() + 1) / w);
  REQUIRE(curve.window_count() >= 1);
  const auto rmse = curve.rmse(), normalised = curve.normalised_rmse(), mean_gamma = curve.mean_gamma();
  CHECK(rmse.rows() == static_cast<Eigen::Index>(curve.window_count()));
  CHECK(rmse.cols() == static_cast<Eigen::Index>(test_p));
  double worst = 0.0;
  for (std::size_t k = 0; k < curve.window_count(); ++k) {
    CHECK(curve.window_ends()[k] == (k + 1) * w);
    for (std::size_t i = 0; i < test_p; ++i) {
      CHECK(rmse(k, i) > 0.0);
      worst = std::max(worst, std::abs(rmse(k, i) - expected.rmse[k][i]) / expected.rmse[k][i]);
      worst =
          std::max(worst, std::abs(normalised(k, i) - expected.normalised[k][i]) / expected.normalised[k][i]);
    }
    // A constant γ normalises by exactly 1 − γ; the state-dependent one by 1 − its mean over the window.
    CHECK(mean_gamma(k, 2) == 0.9875);
    CHECK(normalised(k, 2) == rmse(k, 2) * (1.0 - 0.9875));
    CHECK(normalised(k, 0) == rmse(k, 0));
    CHECK(mean_gamma(k, 4) > 0.0);
    CHECK(mean_gamma(k, 4) < 0.95);
  }
  CHECK(worst < 1e-9);

  // The overall error over the final span of finished windows, against the offline span directly.
  const std::size_t windows = curve.window_count() >= 2 ? 2 : 1, span = windows * w;
  const Eigen::VectorXd final_rmse = curve.final_rmse(span),
                        final_normalised = curve.final_normalised_rmse(span);
  const std::size_t end = curve.window_count() * w;
  for (std::size_t i = 0; i < test_p; ++i) {
    double squares = 0.0, gammas = 0.0;
    for (std::size_t t = end - span; t < end; ++t) {
      const double e = run.v[t][i] - offline_return(run, i, t, horizons[i]);
      squares += e * e;
      gammas += run.gamma[t][i];
    }
    const double r = std::sqrt(squares / static_cast<double>(span));
    CHECK(close(final_rmse[i], r, 1e-9));
    CHECK(close(final_normalised[i], r * (1.0 - gammas / static_cast<double>(span)), 1e-9));
  }
}

TEST_CASE("nothing is reported before the delay has passed", "[learning_curve]") {
  learning_curve_options options;
  options.window = 400;
  learning_curve<double> curve(test_discounts, test_discount_of, test_ranges, options);
  const std::size_t first_row = options.window + curve.max_horizon() - 1;  // steps until window 0 is finished
  Eigen::VectorXd v = Eigen::VectorXd::Constant(test_p, 0.25), r = Eigen::VectorXd::Constant(test_p, 0.5);
  Eigen::VectorXd gammas(4);
  gammas << 0.0, 0.8, 0.9875, 0.95;
  for (std::size_t step = 1; step <= first_row + 2 * options.window; ++step) {
    curve.step(v, r, gammas);
    REQUIRE(curve.steps() == step);
    const std::size_t expected_rows = step < first_row ? 0 : 1 + (step - first_row) / options.window;
    REQUIRE(curve.window_count() == expected_rows);
    for (std::size_t i = 0; i < test_p; ++i) {
      REQUIRE(std::isnan(curve.returns()[i]) == (step < curve.horizon(i)));
      REQUIRE(curve.evaluated(i) == (step < curve.horizon(i) ? 0 : step - curve.horizon(i) + 1));
    }
  }
  CHECK(curve.window_ends() == std::vector<std::uint64_t>{400, 800, 1200});
  // A constant r: the return is (1 − Πγ^H) r / (1 − γ), so the error is the same in every window.
  const double g = std::pow(0.9875, static_cast<double>(curve.horizon(2)));
  CHECK(curve.returns()[2] == Approx(0.5 * (1.0 - g) / (1.0 - 0.9875)).epsilon(1e-12));
  CHECK(curve.rmse()(2, 2) == Approx(std::abs(0.25 - 0.5 * (1.0 - g) / (1.0 - 0.9875))).epsilon(1e-12));
  CHECK(curve.rmse()(0, 0) == Approx(0.25).epsilon(1e-12));

  curve.reset();
  CHECK(curve.steps() == 0);
  CHECK(curve.window_count() == 0);
  CHECK(curve.rmse().rows() == 0);
  CHECK(std::isnan(curve.returns()[0]));
}

TEST_CASE("a long run has no drift, for every block shape", "[learning_curve]") {
  // 100000 steps of GVFs with horizons 39 (γ = 0.8), 1 (γ = 0) and 2 to 5 (blocks of one and two steps): the
  // returns stay exact throughout.
  const std::vector<double> gammas = {0.8, 0.0, 0.01, 0.05, 0.1, 0.2};
  const std::vector<std::size_t> horizons = {39, 1, 2, 3, 4, 5};
  std::vector<discount> discounts;
  std::vector<std::size_t> discount_of;
  for (std::size_t i = 0; i < gammas.size(); ++i) {
    discounts.push_back(discount::constant(gammas[i]));
    discount_of.push_back(i);
  }
  learning_curve<double> curve(discounts, discount_of, {}, learning_curve_options{10000, 1e-3});
  for (std::size_t i = 0; i < gammas.size(); ++i) REQUIRE(curve.horizon(i) == horizons[i]);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t p = gammas.size(), steps = 100000;
  std::vector<double> r(steps);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p)), rt(static_cast<Eigen::Index>(p));
  double worst = 0.0;
  for (std::size_t t = 0; t < steps; ++t) {
    r[t] = unit(rng);
    rt.setConstant(r[t]);
    curve.step(v, rt);
    for (std::size_t i = 0; i < p; ++i) {
      const std::size_t h = horizons[i];
      if (t + 1 < h) continue;
      double g = 0.0;
      for (std::size_t k = h; k-- > 0;) g = r[t + 1 - h + k] + gammas[i] * g;
      worst = std::max(worst, std::abs(curve.returns()[static_cast<Eigen::Index>(i)] - g));
    }
    REQUIRE(curve.returns()[1] == r[t]);
  }
  CHECK(worst < 1e-13);
  CHECK(curve.window_count() == 9);  // the tenth finishes 38 steps after the run
}

TEST_CASE("learning_curve rejects bad input with clear errors", "[learning_curve]") {
  using curve_t = learning_curve<double>;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<discount> one = {discount::constant(0.5)};
  // Construction.
  CHECK_THROWS_AS(curve_t({}, {0}), invalid_input);
  CHECK_THROWS_AS(curve_t(one, {}), invalid_input);
  CHECK_THROWS_WITH(curve_t(one, {0, 1}), Catch::Contains("names discount 1"));
  CHECK_THROWS_WITH(curve_t({discount::constant(1.0)}, {0}), Catch::Contains("[0, 1)"));
  CHECK_THROWS_AS(curve_t({discount::constant(-0.1)}, {0}), invalid_input);
  CHECK_THROWS_AS(curve_t({discount::constant(1.5)}, {0}), invalid_input);
  CHECK_THROWS_AS(curve_t({discount::constant(nan)}, {0}), invalid_input);
  CHECK_THROWS_AS(curve_t({discount::state_dependent(1.0)}, {0}), invalid_input);
  CHECK_THROWS_AS(curve_t({discount::state_dependent(inf)}, {0}), invalid_input);
  CHECK_THROWS_AS(curve_t({discount{0.5, 0.9}}, {0}), invalid_input);  // a constant's bound is the constant
  CHECK_THROWS_WITH(curve_t(one, {0, 0}, {signal_range{}}), Catch::Contains("signal ranges"));
  CHECK_THROWS_WITH(curve_t(one, {0}, {signal_range{1.0, 1.0}}), Catch::Contains("low < high"));
  CHECK_THROWS_AS(curve_t(one, {0}, {signal_range{nan, 1.0}}), invalid_input);
  CHECK_THROWS_AS(curve_t(one, {0}, {signal_range{0.0, inf}}), invalid_input);
  CHECK_THROWS_WITH(curve_t(one, {0}, {}, learning_curve_options{0, 1e-3}), Catch::Contains("window"));
  CHECK_THROWS_AS(curve_t(one, {0}, {}, learning_curve_options{10, 0.0}), invalid_input);
  CHECK_THROWS_AS(curve_t(one, {0}, {}, learning_curve_options{10, nan}), invalid_input);
  CHECK_THROWS_AS(curve_t(one, {0}, {}, learning_curve_options{10, 2.0}), invalid_input);
  CHECK_THROWS_WITH(curve_t({discount::constant(0.999999999)}, {0}), Catch::Contains("horizon beyond"));
  CHECK_THROWS_AS(return_horizon(1.0, {}, 1e-3), invalid_input);
  CHECK_THROWS_AS(return_horizon(-0.5, {}, 1e-3), invalid_input);

  // Steps: every rejected call leaves the curve unchanged.
  curve_t curve({discount::constant(0.5), discount::state_dependent(0.9)}, {0, 1},
                {signal_range{}, {-1.0, 1.0}}, learning_curve_options{10, 1e-3});
  Eigen::VectorXd v = Eigen::VectorXd::Zero(2), r = Eigen::VectorXd::Constant(2, 0.5), g(2);
  g << 0.5, 0.3;
  curve.step(v, r, g);
  CHECK_THROWS_WITH(curve.step(v, r), Catch::Contains("state-dependent"));
  CHECK_THROWS_WITH(curve.step(Eigen::VectorXd::Zero(3), r, g), Catch::Contains("3 predictions"));
  CHECK_THROWS_WITH(curve.step(v, Eigen::VectorXd::Zero(1), g), Catch::Contains("1 cumulants"));
  CHECK_THROWS_WITH(curve.step(v, r, Eigen::VectorXd::Zero(3)), Catch::Contains("one per discount"));
  Eigen::VectorXd bad = v;
  bad[1] = nan;
  CHECK_THROWS_WITH(curve.step(bad, r, g), Catch::Contains("prediction of GVF 1 is not finite"));
  bad = r;
  bad[0] = inf;
  CHECK_THROWS_WITH(curve.step(v, bad, g), Catch::Contains("cumulant of GVF 0 is not finite"));
  bad[0] = 1.5;
  CHECK_THROWS_WITH(curve.step(v, bad, g), Catch::Contains("outside its declared range"));
  bad = r;
  bad[1] = -1.0;  // GVF 1's range is [−1, 1]
  CHECK_NOTHROW(curve.step(v, bad, g));
  Eigen::VectorXd bad_gamma = g;
  bad_gamma[0] = 0.6;
  CHECK_THROWS_WITH(curve.step(v, r, bad_gamma), Catch::Contains("constant gamma"));
  bad_gamma = g;
  bad_gamma[1] = 0.95;  // above its bound 0.9
  CHECK_THROWS_WITH(curve.step(v, r, bad_gamma), Catch::Contains("bound"));
  bad_gamma[1] = -0.1;
  CHECK_THROWS_AS(curve.step(v, r, bad_gamma), invalid_input);
  bad_gamma[1] = nan;
  CHECK_THROWS_AS(curve.step(v, r, bad_gamma), invalid_input);
  CHECK(curve.steps() == 2);

  // The final span: a positive multiple of the window, within the finished windows.
  REQUIRE(curve.horizon(1) == 81);  // range [−1, 1] under γ̄ = 0.9
  for (int t = 0; t < 120; ++t) curve.step(v, r, g);
  REQUIRE(curve.window_count() >= 2);
  CHECK_NOTHROW(curve.final_rmse(20));
  CHECK_THROWS_WITH(curve.final_rmse(0), Catch::Contains("positive multiple"));
  CHECK_THROWS_WITH(curve.final_rmse(15), Catch::Contains("positive multiple"));
  CHECK_THROWS_WITH(curve.final_normalised_rmse(10 * (curve.window_count() + 1)),
                    Catch::Contains("finished windows"));
  CHECK_THROWS_AS(curve.horizon(2), invalid_input);
}

TEST_CASE("learning_curve follows a learner bank with the same gamma vector",
          "[learning_curve][learner_bank]") {
  using nexting::learner_bank;
  using nexting::sparse_features;
  using nexting::td_lambda;
  using nexting::trace_group;
  nexting::testing::smooth_stream stream(4);
  const std::vector<trace_group> groups = {trace_group::constant(0.0, 0.9), trace_group::constant(0.9, 0.9),
                                           trace_group::state_dependent(0.9)};
  const std::vector<std::size_t> group_of = {0, 1, 2, 1};
  learner_bank<float> bank(stream.dimension(), groups, group_of,
                           td_lambda{0.1 / static_cast<double>(stream.active_count())});
  const std::vector<discount> discounts = nexting::eval::discounts_for(groups, 0.95);
  CHECK(discounts[1] == discount::constant(0.9));
  CHECK(discounts[2] == discount::state_dependent(0.95));
  learning_curve<float> curve(discounts, group_of, {}, learning_curve_options{500, 1e-3});
  curve.reserve_windows(8);
  Eigen::VectorXf r(4), gammas(3);
  sparse_features phi(stream.dimension());
  for (int t = 0; t < 4000; ++t) {
    phi = stream.features();
    stream.advance();
    const Eigen::VectorXd& s = stream.sensors();
    gammas << 0.0f, 0.9f, s[0] > 0.8 ? 0.1f : 0.95f;
    r << static_cast<float>(s[1]), static_cast<float>(s[2]), static_cast<float>(s[3]),
        static_cast<float>(s[0]);
    curve.step(bank.predictions(), r, gammas);  // v_t = φ_tᵀθ_t, before the update
    bank.step(phi, stream.features(), r, gammas);
  }
  REQUIRE(curve.window_count() == (4000 - curve.max_horizon() + 1) / 500);
  const auto curve_rows = curve.normalised_rmse();
  for (Eigen::Index i = 0; i < 4; ++i) {
    CHECK(std::isfinite(curve_rows(curve_rows.rows() - 1, i)));
    CHECK(curve_rows(curve_rows.rows() - 1, i) < curve_rows(0, i));  // it learns
  }
}

TEST_CASE("learning_curve accessors name an out-of-range index with invalid_input", "[learning_curve][errors]") {
  learning_curve<double> curve({discount::constant(0.5)}, {0, 0});
  CHECK_THROWS_MATCHES(curve.discount_at(1), invalid_input,
                       Catch::Message("learning_curve: discount 1 is out of range for 1 discounts"));
  CHECK_THROWS_MATCHES(curve.discount_of(2), invalid_input,
                       Catch::Message("learning_curve: GVF index 2 is out of range for 2 GVFs"));
  CHECK_THROWS_AS(curve.range(2), invalid_input);
  CHECK_THROWS_AS(curve.horizon(2), invalid_input);
}

TEST_CASE("learning_curve::check validates a step without taking it", "[learning_curve][errors]") {
  learning_curve<double> curve({discount::constant(0.5), discount::state_dependent(0.9)}, {0, 1});
  const Eigen::Vector2d v(0.1, 0.2), r(0.5, 0.5), good(0.5, 0.8), bad(0.5, 0.95);
  CHECK_NOTHROW(curve.check(v, r, good));
  CHECK_THROWS_WITH(curve.check(v, r, bad), Catch::Contains("discount 1 must be a finite number in [0, 0.9]"));
  CHECK_THROWS_WITH(curve.check(v, r), Catch::Contains("discount 1 is state-dependent"));
  CHECK(curve.steps() == 0);
  curve.step(v, r, good);
  CHECK(curve.steps() == 1);
}
