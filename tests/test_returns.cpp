#include "nexting/eval/returns.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using nexting::invalid_input;
using nexting::eval::compute_returns;
using nexting::eval::compute_returns_in_place;
using nexting::eval::compute_returns_per_gvf;
using nexting::eval::defined_steps;
using nexting::eval::return_options;
using nexting::eval::row_matrix;

namespace {

row_matrix<double> random_cumulants(Eigen::Index steps, Eigen::Index gvfs, std::uint64_t seed,
                                    double lo = -1.0, double hi = 2.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(lo, hi);
  row_matrix<double> r(steps, gvfs);
  for (Eigen::Index t = 0; t < steps; ++t)
    for (Eigen::Index i = 0; i < gvfs; ++i) r(t, i) = unit(rng);
  return r;
}

// G_t = Σ_k (Π_{j=1}^{k} γ_{t+j}) r_{t+k+1}, summed forward; row m of gamma(·) holds γ_{m+1}.
template <class Gamma>
double forward_return(const row_matrix<double>& r, Eigen::Index i, Eigen::Index t, Gamma&& gamma) {
  double sum = 0.0, discount = 1.0;
  for (Eigen::Index k = 0; t + k < r.rows(); ++k) {
    sum += discount * r(t + k, i);
    discount *= gamma(t + k);
  }
  return sum;
}

double max_relative_error(const row_matrix<double>& a, const row_matrix<double>& b) {
  double worst = 0.0;
  for (Eigen::Index t = 0; t < a.rows(); ++t)
    for (Eigen::Index i = 0; i < a.cols(); ++i)
      worst = std::max(worst, std::abs(a(t, i) - b(t, i)) / std::max(1.0, std::abs(b(t, i))));
  return worst;
}

// The number of leading steps with D_t B ≤ tolerance, D_t = Π_{s ≥ t} γ row s, from the definition.
template <class Gamma>
std::size_t expected_defined(Eigen::Index steps, Gamma&& gamma, double bound, double tolerance) {
  std::size_t count = 0;
  for (Eigen::Index t = 0; t < steps; ++t) {
    double tail = 1.0;
    for (Eigen::Index s = t; s < steps; ++s) tail *= gamma(s);
    if (bound == 0.0 || tail == 0.0 || tail * bound <= tolerance) ++count;
  }
  return count;
}

}  // namespace

TEST_CASE("returns with constant gammas equal the forward sum", "[returns]") {
  const std::vector<double> gammas = {0.0, 0.5, 0.9, 0.9875, 0.999, 1.0};
  const row_matrix<double> r = random_cumulants(300, static_cast<Eigen::Index>(gammas.size()), 1);
  const auto table = compute_returns(r, gammas);
  REQUIRE(table.values.rows() == 300);
  REQUIRE(table.values.cols() == 6);
  row_matrix<double> expected(r.rows(), r.cols());
  for (Eigen::Index i = 0; i < r.cols(); ++i)
    for (Eigen::Index t = 0; t < r.rows(); ++t)
      expected(t, i) =
          forward_return(r, i, t, [&](Eigen::Index) { return gammas[static_cast<std::size_t>(i)]; });
  CHECK(max_relative_error(table.values, expected) < 1e-12);
  // γ = 0: the return is the next cumulant.
  CHECK(table.values.col(0) == r.col(0));

  SECTION("float output, double recursion") {
    const auto single = compute_returns<float>(r, gammas);
    CHECK(max_relative_error(single.values.cast<double>(), expected) < 1e-6);
    CHECK(single.tails.defined_until == table.tails.defined_until);
  }
  SECTION("in place") {
    row_matrix<double> data = r;
    const auto tails = compute_returns_in_place(data, gammas);
    CHECK(data == table.values);
    CHECK(tails.defined_until == table.tails.defined_until);
  }
  SECTION("a column-major input") {
    const Eigen::MatrixXd column_major = r;
    CHECK(compute_returns(column_major, gammas).values == table.values);
  }
}

TEST_CASE("returns with state-dependent gammas equal the forward sum", "[returns]") {
  const Eigen::Index steps = 400, groups = 4;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd gammas(steps, groups);
  for (Eigen::Index t = 0; t < steps; ++t) {
    gammas(t, 0) = unit(rng) < 0.1 ? 0.0 : 0.95;  // terminations, γ = 0 exactly
    gammas(t, 1) = unit(rng) < 0.5 ? 0.1 : 0.95;  // like the paper's power GVF
    gammas(t, 2) = 0.999 + 0.001 * unit(rng);     // near 1, sometimes 1
    gammas(t, 3) = unit(rng);                     // anything in [0, 1]
  }
  gammas(17, 2) = 1.0;
  const std::vector<std::size_t> group_of = {2, 0, 1, 3, 0, 2, 1};
  const row_matrix<double> r = random_cumulants(steps, static_cast<Eigen::Index>(group_of.size()), 3);
  const auto table = compute_returns(r, gammas, group_of);
  row_matrix<double> expected(r.rows(), r.cols());
  for (Eigen::Index i = 0; i < r.cols(); ++i)
    for (Eigen::Index t = 0; t < r.rows(); ++t)
      expected(t, i) = forward_return(r, i, t, [&](Eigen::Index m) {
        return gammas(m, static_cast<Eigen::Index>(group_of[static_cast<std::size_t>(i)]));
      });
  CHECK(max_relative_error(table.values, expected) < 1e-12);

  SECTION("the tails follow the rule, GVF by GVF") {
    for (std::size_t i = 0; i < group_of.size(); ++i) {
      const auto g = static_cast<Eigen::Index>(group_of[i]);
      const auto col = r.col(static_cast<Eigen::Index>(i));
      const double magnitude = col.cwiseAbs().maxCoeff(), range = col.maxCoeff() - col.minCoeff();
      const double gamma_max = gammas.col(g).maxCoeff();
      const double bound =
          gamma_max < 1.0 ? magnitude / (1.0 - gamma_max) : std::numeric_limits<double>::infinity();
      CHECK(table.tails.bound[i] == Approx(bound));
      CHECK(table.tails.tolerance[i] == Approx(1e-3 * range));
      CHECK(table.tails.defined_until[i] ==
            expected_defined(
                steps, [&](Eigen::Index m) { return gammas(m, g); }, bound, 1e-3 * range));
    }
    // The group with γ = 1 somewhere has an infinite bound, so only steps before a later γ = 0 would count;
    // it has none.
    CHECK(table.tails.defined_until[0] == 0);
    CHECK(defined_steps(table.tails) == 0);
    CHECK(
        defined_steps(table.tails, {1, 2, 3}) ==
        std::min({table.tails.defined_until[1], table.tails.defined_until[2], table.tails.defined_until[3]}));
  }
  SECTION("one sequence per GVF, and in place") {
    Eigen::MatrixXd per_gvf(steps, static_cast<Eigen::Index>(group_of.size()));
    for (std::size_t i = 0; i < group_of.size(); ++i)
      per_gvf.col(static_cast<Eigen::Index>(i)) = gammas.col(static_cast<Eigen::Index>(group_of[i]));
    CHECK(compute_returns_per_gvf(r, per_gvf).values == table.values);
    row_matrix<double> data = r;
    compute_returns_in_place(data, gammas, group_of);
    CHECK(data == table.values);
  }
}

TEST_CASE("returns: the undefined tail of a constant gamma", "[returns]") {
  // Cumulants in [0, 1] with min 0 and max 1: B = 1/(1 − γ), tolerance 1e-3, so the last m − 1 steps are
  // undefined, m the smallest integer with γ^m/(1 − γ) ≤ 1e-3.
  const Eigen::Index steps = 3000;
  const std::vector<double> gammas = {0.0, 0.8, 0.95, 0.9875};
  row_matrix<double> r = random_cumulants(steps, 4, 4, 0.0, 1.0);
  r.row(5).setZero();
  r.row(6).setOnes();
  const auto table = compute_returns(r, gammas);
  for (std::size_t i = 0; i < gammas.size(); ++i) {
    const double gamma = gammas[i];
    const std::size_t undefined =
        gamma == 0.0
            ? 0
            : static_cast<std::size_t>(std::ceil(std::log(1e-3 * (1.0 - gamma)) / std::log(gamma))) - 1;
    CHECK(table.tails.defined_until[i] == static_cast<std::size_t>(steps) - undefined);
  }
  CHECK(table.tails.defined_until[3] == static_cast<std::size_t>(steps) - 897);  // about 90 s at 10 Hz
  CHECK(table.defined_steps() == static_cast<std::size_t>(steps) - 897);

  SECTION("defined returns are within the tolerance of the returns of a longer run") {
    const row_matrix<double> longer = random_cumulants(steps + 4000, 4, 40, 0.0, 1.0);
    row_matrix<double> prefix = longer.topRows(steps);
    prefix.row(5).setZero();
    prefix.row(6).setOnes();
    row_matrix<double> full = longer;
    full.topRows(steps) = prefix;
    const auto truncated = compute_returns(prefix, gammas), reference = compute_returns(full, gammas);
    for (std::size_t i = 0; i < gammas.size(); ++i) {
      double worst = 0.0;
      for (std::size_t t = 0; t < truncated.tails.defined_until[i]; ++t)
        worst = std::max(
            worst, std::abs(truncated.values(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i)) -
                            reference.values(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i))));
      CHECK(worst <= 1e-3);
    }
  }
  SECTION("a looser tolerance defines more steps") {
    return_options options;
    options.relative_tolerance = 1e-2;
    CHECK(compute_returns(r, gammas, options).tails.defined_until[3] > table.tails.defined_until[3]);
  }
}

TEST_CASE("returns: tails of special signals", "[returns]") {
  const Eigen::Index steps = 100;
  SECTION("a cumulant that is always 0 is defined everywhere, even at gamma 1") {
    const row_matrix<double> r = row_matrix<double>::Zero(steps, 1);
    const auto table = compute_returns(r, {1.0});
    CHECK(table.tails.defined_until[0] == static_cast<std::size_t>(steps));
    CHECK(table.tails.bound[0] == 0.0);
  }
  SECTION("a constant cumulant is measured against its magnitude") {
    const row_matrix<double> r = row_matrix<double>::Constant(steps, 1, 2.0);
    const auto table = compute_returns(r, {0.5});
    // B = 2 / 0.5 = 4, tolerance 1e-3 × 2: 0.5^m ≤ 5e-4 first at m = 11.
    CHECK(table.tails.bound[0] == 4.0);
    CHECK(table.tails.defined_until[0] == static_cast<std::size_t>(steps) - 10);
  }
  SECTION("gamma 1 ends at the last termination") {
    const row_matrix<double> r = random_cumulants(steps, 1, 5, 0.0, 1.0);
    Eigen::MatrixXd gammas = Eigen::MatrixXd::Ones(steps, 1);
    gammas(60, 0) = 0.0;
    const auto table = compute_returns(r, gammas, {0});
    CHECK(table.tails.defined_until[0] == 61);
    // Before the termination the return is the finite sum up to it.
    CHECK(table.values(0, 0) == Approx(r.col(0).head(61).sum()));
  }
}

TEST_CASE("returns: bad input is rejected", "[returns]") {
  const row_matrix<double> r = random_cumulants(10, 2, 6);
  const Eigen::MatrixXd gammas = Eigen::MatrixXd::Constant(10, 1, 0.9);
  CHECK_THROWS_AS(compute_returns(row_matrix<double>(0, 2), {0.9, 0.9}), invalid_input);
  CHECK_THROWS_AS(compute_returns(row_matrix<double>(3, 0), std::vector<double>{}), invalid_input);
  CHECK_THROWS_WITH(compute_returns(r, {0.9}), Catch::Contains("expected one per GVF (2)"));
  CHECK_THROWS_WITH(compute_returns(r, {0.9, 1.5}), Catch::Contains("gamma of GVF 1"));
  CHECK_THROWS_AS(compute_returns(r, {-0.1, 0.5}), invalid_input);
  CHECK_THROWS_AS(compute_returns(r, {std::nan(""), 0.5}), invalid_input);
  row_matrix<double> bad = r;
  bad(4, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(compute_returns(bad, {0.9, 0.9}), Catch::Contains("GVF 1 at step 4 is not finite"));
  bad(4, 1) = std::nan("");
  CHECK_THROWS_AS(compute_returns(bad, {0.9, 0.9}), invalid_input);
  // Sequences.
  CHECK_THROWS_WITH(compute_returns(r, gammas, {0}), Catch::Contains("group_of has 1 entries"));
  CHECK_THROWS_WITH(compute_returns(r, gammas, {0, 1}), Catch::Contains("GVF 1 names gamma sequence 1"));
  CHECK_THROWS_WITH(compute_returns(r, Eigen::MatrixXd::Constant(9, 1, 0.9), {0, 0}),
                    Catch::Contains("9 rows"));
  Eigen::MatrixXd bad_gammas = gammas;
  bad_gammas(3, 0) = 1.0 + 1e-12;
  CHECK_THROWS_WITH(compute_returns(r, bad_gammas, {0, 0}), Catch::Contains("sequence 0 at step 3"));
  CHECK_THROWS_AS(compute_returns_per_gvf(r, gammas), invalid_input);
  return_options options;
  options.relative_tolerance = 0.0;
  CHECK_THROWS_AS(compute_returns(r, {0.9, 0.9}, options), invalid_input);
  CHECK_THROWS_AS(defined_steps(compute_returns(r, {0.9, 0.9}).tails, {2}), invalid_input);
  // In place: a rejected call leaves the data as it was.
  row_matrix<double> data = r;
  data(9, 0) = std::nan("");
  const row_matrix<double> before = data;
  CHECK_THROWS_AS(compute_returns_in_place(data, {0.9, 0.9}), invalid_input);
  CHECK(data.topRows(9) == before.topRows(9));
  CHECK(std::isnan(data(9, 0)));
}

TEST_CASE("returns: a return beyond the output type is an error, before anything is written", "[returns][errors]") {
  const double big = std::numeric_limits<double>::max() / 2;
  row_matrix<double> r = row_matrix<double>::Constant(4, 2, 1.0);
  r.col(1).setConstant(big);  // G_2 = big + 0.9 big is still finite, G_1 is not
  CHECK_THROWS_AS(compute_returns(r, {0.9, 0.9}), invalid_input);
  CHECK_THROWS_WITH(compute_returns(r, {0.9, 0.9}), Catch::Contains("the return of GVF 1 at step 1 is inf, beyond the largest double"));
  CHECK_THROWS_WITH(compute_returns(r, Eigen::MatrixXd::Constant(4, 1, 0.9), {0, 0}), Catch::Contains("GVF 1 at step 1"));
  const row_matrix<double> before = r;
  CHECK_THROWS_AS(compute_returns_in_place(r, {0.9, 0.9}), invalid_input);
  CHECK(r == before);
  // In float, a return above FLT_MAX is the overflow, though it is finite in double.
  const row_matrix<float> f = row_matrix<float>::Constant(3, 1, 3e38f);
  CHECK_THROWS_WITH(compute_returns<float>(f, {0.5}), Catch::Contains("beyond the largest float"));
  CHECK_NOTHROW(compute_returns<double>(f, {0.5}));
  // Large but within range: computed as before.
  CHECK_NOTHROW(compute_returns(row_matrix<double>::Constant(3, 1, 1e300), {0.9}));
}

TEST_CASE("streamed returns, rows given forward and then backward, equal compute_returns bit for bit", "[returns]") {
  const Eigen::Index steps = 600, groups = 3;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd gammas(steps, groups);
  for (Eigen::Index t = 0; t < steps; ++t) {
    gammas(t, 0) = 0.9;
    gammas(t, 1) = unit(rng) < 0.2 ? 0.0 : 0.97;
    gammas(t, 2) = unit(rng) < 0.5 ? 0.1 : 0.99;
  }
  const std::vector<std::size_t> group_of = {0, 1, 2, 1, 0};
  row_matrix<float> r = random_cumulants(steps, 5, 9, 0.0, 1.0).cast<float>();
  r.col(4).setZero();  // a GVF whose cumulant is always 0: defined everywhere
  const auto table = compute_returns<float>(r, gammas, group_of);
  nexting::eval::streamed_returns<float> streamed(group_of, groups);
  for (Eigen::Index t = 0; t < steps; ++t) streamed.forward(r.row(t), gammas.row(t));
  row_matrix<float> values(steps, 5);
  Eigen::VectorXd g;
  std::size_t first_all_defined = 0;
  for (Eigen::Index t = steps; t-- > 0;) {
    const bool all = streamed.backward(r.row(t), gammas.row(t), g);
    values.row(t) = g.cast<float>().transpose();
    if (all && first_all_defined == 0) first_all_defined = static_cast<std::size_t>(t) + 1;
  }
  CHECK(values == table.values);
  CHECK(streamed.tails().defined_until == table.tails.defined_until);
  CHECK(streamed.tails().bound == table.tails.bound);
  CHECK(streamed.tails().tolerance == table.tails.tolerance);
  CHECK(first_all_defined == defined_steps(table.tails));
  CHECK(first_all_defined > 0);

  SECTION("bad rows are refused, naming what was wrong") {
    nexting::eval::streamed_returns<float> s(group_of, groups);
    Eigen::RowVectorXf bad = r.row(0);
    bad[2] = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH(s.forward(bad, gammas.row(0)), Catch::Contains("cumulant of GVF 2 at step 0 is not finite"));
    CHECK_THROWS_WITH(s.forward(r.row(0).head(4), gammas.row(0)), Catch::Contains("4 cumulants, expected one per GVF (5)"));
    Eigen::RowVectorXd over = gammas.row(0);
    over[1] = 1.5;
    CHECK_THROWS_WITH(s.forward(r.row(0), over), Catch::Contains("gamma of sequence 1 at step 0"));
    CHECK(s.steps() == 0);  // nothing taken
    CHECK_THROWS_WITH(s.backward(r.row(0), gammas.row(0), g), Catch::Contains("no steps"));
    s.forward(r.row(0), gammas.row(0));
    s.backward(r.row(0), gammas.row(0), g);
    CHECK_THROWS_WITH(s.backward(r.row(0), gammas.row(0), g), Catch::Contains("more rows than forward() (1)"));
    CHECK_THROWS_WITH(s.forward(r.row(0), gammas.row(0)), Catch::Contains("after the backward pass began"));
    CHECK_THROWS_WITH(nexting::eval::streamed_returns<float>({0, 3}, 3), Catch::Contains("names gamma sequence 3"));
  }
  SECTION("a return beyond float is an error at its step") {
    nexting::eval::streamed_returns<float> s({0}, 1);
    const Eigen::Matrix<double, 1, 1> big(3e38), gamma(0.9);
    s.forward(big, gamma);
    s.forward(big, gamma);
    CHECK_NOTHROW(s.backward(big, gamma, g));
    CHECK_THROWS_WITH(s.backward(big, gamma, g), Catch::Contains("return of GVF 0 at step 0") && Catch::Contains("float"));
  }
}
