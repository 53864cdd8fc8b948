#include "nexting/eval/offline_optimum.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "nexting/eval/returns.hpp"
#include "nexting/features/tile_coder.hpp"

using nexting::invalid_input;
using nexting::sparse_features;
using nexting::eval::offline_accumulator;
using nexting::eval::offline_layout;
using nexting::eval::offline_method;
using nexting::eval::offline_options;
using nexting::eval::offline_solution;
using nexting::eval::row_matrix;

namespace {

// A small tile-coded run: three smooth sensors, strip and joint tilings (n = 105 with the bias, 15 active),
// and five cumulants at γ ∈ {0, 0.5, 0.8, 0.9, 0.95}: three sensors, a feature component and a product.
struct run {
  std::vector<sparse_features> phis;  // φ_t, t < T
  row_matrix<double> cumulants;       // row t: r_{t+1}
  std::vector<double> gammas = {0.0, 0.8, 0.95, 0.9, 0.5};
  std::size_t dimension = 0;
};

run make_run(std::size_t steps, std::uint64_t seed) {
  nexting::tile_coder_options options;
  options.seed = seed;
  nexting::tile_coder coder(
      std::vector<nexting::input_range>(3, nexting::input_range{0.0, 1.0}),
      {nexting::tiling_spec::strip(6, 4, {0, 1, 2}), nexting::tiling_spec::joint(4, 2, {{0, 1}})}, options);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  Eigen::VectorXd x(3), walk = Eigen::VectorXd::Zero(3);
  run out;
  out.dimension = coder.dimension();
  out.cumulants.resize(static_cast<Eigen::Index>(steps), 5);
  sparse_features phi;
  for (std::size_t t = 0; t <= steps; ++t) {
    for (Eigen::Index k = 0; k < 3; ++k) {
      walk[k] = 0.97 * walk[k] + noise(rng);
      x[k] = std::min(
          1.0, std::max(0.0, 0.5 + 0.4 * std::sin(0.03 * static_cast<double>((k + 1) * t) + k) + walk[k]));
    }
    coder.encode(x, phi);
    if (t > 0) {  // r_t, the cumulant of the step from t − 1 to t
      const auto row = static_cast<Eigen::Index>(t - 1);
      out.cumulants(row, 0) = x[0];
      out.cumulants(row, 1) = x[1];
      out.cumulants(row, 2) = x[2];
      out.cumulants(row, 3) = phi.contains(7) ? 1.0 : 0.0;
      out.cumulants(row, 4) = 4.0 * x[0] * x[2] - 1.0;
    }
    if (t < steps) out.phis.push_back(phi);
  }
  return out;
}

Eigen::MatrixXd dense(const std::vector<sparse_features>& phis, std::size_t steps, std::size_t n) {
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(steps), static_cast<Eigen::Index>(n));
  for (std::size_t t = 0; t < steps; ++t)
    for (auto j : phis[t]) phi(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(j)) = 1.0;
  return phi;
}

offline_accumulator accumulate(const run& data, const row_matrix<double>& returns, std::size_t steps,
                               offline_layout layout = {}, std::size_t threads = 1) {
  offline_accumulator accumulator(data.dimension, static_cast<std::size_t>(returns.cols()), layout);
  if (threads > 1) accumulator.set_threads(std::min(threads, offline_accumulator::max_threads()));
  for (std::size_t t = 0; t < steps; ++t)
    accumulator.add(data.phis[t], returns.row(static_cast<Eigen::Index>(t)));
  return accumulator;
}

// The problem every test case below shares: T = 2000, its returns, the defined prefix and the dense Φ.
struct problem {
  run data = make_run(2000, 11);
  nexting::eval::return_table<double> returns = nexting::eval::compute_returns(data.cumulants, data.gammas);
  std::size_t steps = returns.defined_steps();
  Eigen::MatrixXd phi = dense(data.phis, steps, data.dimension);
  Eigen::MatrixXd targets = returns.values.topRows(static_cast<Eigen::Index>(steps));
};

const problem& shared_problem() {
  static const problem p;
  return p;
}

}  // namespace

TEST_CASE("offline optimum: the problem is as intended", "[offline]") {
  const problem& p = shared_problem();
  CHECK(p.data.dimension == 105);
  CHECK(p.steps == 2000 - 193);  // γ = 0.95 sets the defined prefix
  // ΦᵀΦ is singular: each tiling's indicators sum to the bias column.
  CHECK(Eigen::FullPivLU<Eigen::MatrixXd>(p.phi.transpose() * p.phi).rank() < 105);
}

TEST_CASE("offline optimum: the statistics equal the direct sums", "[offline][threads]") {
  const problem& p = shared_problem();
  const Eigen::MatrixXd gram = p.phi.transpose() * p.phi;

  SECTION("integer returns: exact") {
    // Returns rounded to integers keep every sum exact in double, so the interval sums C_b − C_a must
    // match the direct Σ φ_t G_tᵀ bit for bit.
    const row_matrix<double> integer = (p.returns.values * 1000.0).array().round().matrix();
    const offline_accumulator accumulator = accumulate(p.data, integer, p.steps);
    const Eigen::MatrixXd direct = p.phi.transpose() * integer.topRows(static_cast<Eigen::Index>(p.steps));
    CHECK(accumulator.gram() == gram);
    CHECK(accumulator.cross() == direct);
    CHECK(accumulator.return_sums() ==
          integer.topRows(static_cast<Eigen::Index>(p.steps)).colwise().sum().transpose());
    CHECK(accumulator.steps() == p.steps);
    CHECK(accumulator.gram_count(0, 0) == static_cast<std::uint32_t>(gram(0, 0)));
    CHECK(accumulator.gram_count(104, 3) == static_cast<std::uint32_t>(gram(3, 104)));
  }
  SECTION("real returns: equal up to rounding") {
    const offline_accumulator accumulator = accumulate(p.data, p.returns.values, p.steps);
    const Eigen::MatrixXd direct = p.phi.transpose() * p.targets;
    CHECK((accumulator.cross() - direct).cwiseAbs().maxCoeff() <= 1e-12 * direct.cwiseAbs().maxCoeff());
    CHECK((accumulator.return_sum_squares() - p.targets.array().square().colwise().sum().matrix().transpose())
              .cwiseAbs()
              .maxCoeff() <= 1e-12 * p.targets.array().square().sum());
  }
  SECTION("batches, tiles, panels and threads do not change a bit") {
    const offline_accumulator reference = accumulate(p.data, p.returns.values, p.steps);
    // (Threads only where batches are few: a parallel region per 7-step batch is slow on a busy machine.)
    const std::vector<std::pair<offline_layout, std::size_t>> variants = {{offline_layout{7, 16, 2}, 1},
                                                                          {offline_layout{1, 1, 1}, 1},
                                                                          {offline_layout{64, 50, 3}, 1},
                                                                          {offline_layout{256, 16, 8}, 2},
                                                                          {offline_layout{}, 2}};
    for (const auto& [layout, threads] : variants) {
      const offline_accumulator other = accumulate(p.data, p.returns.values, p.steps, layout, threads);
      CHECK(other.gram() == reference.gram());
      CHECK(other.cross() == reference.cross());
      CHECK(other.return_sum_squares() == reference.return_sum_squares());
    }
  }
  SECTION("statistics read mid-run, then more steps") {
    offline_accumulator accumulator(p.data.dimension, 5, offline_layout{100, 0, 0});
    for (std::size_t t = 0; t < p.steps; ++t) {
      accumulator.add(p.data.phis[t], p.returns.values.row(static_cast<Eigen::Index>(t)));
      if (t == 250 || t == 1234) {
        const auto head = static_cast<Eigen::Index>(t + 1);
        CHECK((accumulator.cross() - p.phi.topRows(head).transpose() * p.targets.topRows(head))
                  .cwiseAbs()
                  .maxCoeff() < 1e-9);
        CHECK(accumulator.gram() == p.phi.topRows(head).transpose() * p.phi.topRows(head));
      }
    }
    CHECK((accumulator.cross() - p.phi.transpose() * p.targets).cwiseAbs().maxCoeff() < 1e-9);
    accumulator.reset();
    CHECK(accumulator.steps() == 0);
    CHECK(accumulator.gram().isZero(0));
    CHECK(accumulator.cross().isZero(0));
  }
}

TEST_CASE("offline optimum: equal to the dense least-squares solution", "[offline][threads]") {
  const problem& p = shared_problem();
  offline_accumulator accumulator(p.data.dimension, 5);
  CHECK(nexting::eval::add_defined(accumulator, p.data.phis, p.returns) == p.steps);

  // The reference: the minimum-norm least-squares solution of the dense Φ θ = G, by Eigen's complete
  // orthogonal decomposition of Φ itself (not of the normal equations).
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(p.phi);
  const Eigen::MatrixXd theta_ref = cod.solve(p.targets);
  const Eigen::MatrixXd predictions_ref = p.phi * theta_ref;
  const double scale = p.targets.cwiseAbs().maxCoeff();
  const Eigen::ArrayXd rmse_ref =
      ((predictions_ref - p.targets).array().square().colwise().sum() / static_cast<double>(p.steps))
          .sqrt()
          .transpose();

  SECTION("ridge Cholesky, the default") {
    const offline_solution<double> solution = accumulator.solve();
    CHECK(solution.method == offline_method::ridge_cholesky);
    CHECK(solution.steps == p.steps);
    CHECK(solution.rank == 105);
    // ε = 1e-6 × trace/n, trace = Σ_t |φ_t|.
    CHECK(solution.ridge == Approx(1e-6 * p.phi.sum() / 105.0).epsilon(1e-12));
    REQUIRE(solution.weights.rows() == 105);
    REQUIRE(solution.weights.cols() == 5);
    // Predictions are unique. The ridge shrinks the directions of small eigenvalues of ΦᵀΦ (the smallest
    // nonzero one is 0.75 here) by ε/λ: measured 2.7e-5 of the returns' scale in predictions, 1.8e-4 of
    // the largest weight in the weights (the ridge solution tends to the minimum-norm one).
    CHECK((p.phi * solution.weights - predictions_ref).cwiseAbs().maxCoeff() <= 1e-4 * scale);
    CHECK((solution.weights - theta_ref).cwiseAbs().maxCoeff() <= 1e-3 * theta_ref.cwiseAbs().maxCoeff());
    // Its training RMSE is the direct one, and above the optimum's by a relative 2e-10 (measured).
    const Eigen::VectorXd rmse = accumulator.training_rmse(solution);
    const Eigen::ArrayXd direct = ((p.phi * solution.weights - p.targets).array().square().colwise().sum() /
                                   static_cast<double>(p.steps))
                                      .sqrt()
                                      .transpose();
    CHECK((rmse.array() - direct).abs().maxCoeff() <= 1e-9 * scale);
    CHECK(((rmse.array() - rmse_ref) / rmse_ref).maxCoeff() <= 1e-8);
    CHECK(((rmse.array() - rmse_ref) / rmse_ref).minCoeff() >= -1e-9);
    CHECK(rmse.maxCoeff() < 0.5 * scale);  // a real fit
  }
  SECTION("a 100x smaller ridge: tight") {
    offline_options options;
    options.relative_ridge = 1e-8;
    const offline_solution<double> solution = accumulator.solve(options);
    CHECK((p.phi * solution.weights - predictions_ref).cwiseAbs().maxCoeff() <=
          1e-6 * scale);  // measured 2.7e-7
    CHECK((solution.weights - theta_ref).cwiseAbs().maxCoeff() <=
          2e-5 * theta_ref.cwiseAbs().maxCoeff());  // 1.9e-6
  }
  SECTION("the minimum-norm path") {
    offline_options options;
    options.method = offline_method::min_norm;
    const offline_solution<double> solution = accumulator.solve(options);
    CHECK(solution.ridge == 0.0);
    CHECK(solution.rank == static_cast<std::size_t>(cod.rank()));
    CHECK(solution.rank < 105);
    CHECK((p.phi * solution.weights - predictions_ref).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    CHECK((solution.weights - theta_ref).cwiseAbs().maxCoeff() <= 1e-8 * theta_ref.cwiseAbs().maxCoeff());
  }
  SECTION("a larger ridge costs fit, a smaller one approaches the optimum") {
    double previous = std::numeric_limits<double>::infinity();
    for (double relative : {1e-2, 1e-4, 1e-6, 1e-8}) {
      offline_options options;
      options.relative_ridge = relative;
      const double error =
          (p.phi * accumulator.solve(options).weights - predictions_ref).cwiseAbs().maxCoeff();
      CHECK(error < previous);
      previous = error;
    }
  }
  SECTION("float weights and predictions") {
    const offline_solution<float> single = accumulator.solve<float>();
    const offline_solution<double> twice = accumulator.solve<double>();
    CHECK((single.weights.cast<double>() - twice.weights).cwiseAbs().maxCoeff() <=
          1e-5 * twice.weights.cwiseAbs().maxCoeff());
    for (std::size_t t : {0, 500, 1800}) {
      const Eigen::VectorXd expected = (p.phi.row(static_cast<Eigen::Index>(t)) * twice.weights).transpose();
      CHECK((twice.predict(p.data.phis[t]) - expected).cwiseAbs().maxCoeff() <= 1e-12 * scale);
      CHECK((single.predict(p.data.phis[t]).cast<double>() - expected).cwiseAbs().maxCoeff() <= 1e-5 * scale);
    }
  }
  SECTION("solve_and_release: the same solution from the statistics in place, which are then gone") {
    const offline_solution<double> kept = accumulator.solve();
    for (std::size_t threads : {1, 2}) {
      offline_accumulator once = accumulate(p.data, p.returns.values, p.steps, {}, threads);
      const offline_solution<double> released = once.solve_and_release();
      CHECK(released.ridge == kept.ridge);
      CHECK(released.rank == kept.rank);
      CHECK(released.steps == kept.steps);
      // The same factorisation; the solve with a row-major right-hand side rounds differently, which the
      // ridge's condition number (about 1e8 here) shows in the weights; predictions agree closely.
      CHECK((released.weights - kept.weights).cwiseAbs().maxCoeff() <= 1e-6 * kept.weights.cwiseAbs().maxCoeff());
      CHECK((p.phi * (released.weights - kept.weights)).cwiseAbs().maxCoeff() <= 1e-9 * scale);
      CHECK_THROWS_WITH(once.solve(), Catch::Contains("freed the statistics; reset() to start again"));
      CHECK_THROWS_WITH(once.add(p.data.phis[0], p.returns.values.row(0)), Catch::Contains("freed the statistics"));
      CHECK_THROWS_WITH(once.gram_count(0, 0), Catch::Contains("freed the statistics"));
      once.reset();  // usable again
      CHECK(nexting::eval::add_defined(once, p.data.phis, p.returns) == p.steps);
      CHECK(once.solve().weights == kept.weights);
    }
    offline_options options;
    options.method = offline_method::min_norm;
    offline_accumulator once = accumulate(p.data, p.returns.values, p.steps, {}, 1);
    CHECK(once.solve_and_release(options).weights == accumulator.solve(options).weights);
    offline_options tiny;
    tiny.relative_ridge = 1e-300;  // too small for the rounding: the factorisation fails
    offline_accumulator failing = accumulate(p.data, p.returns.values, p.steps, {}, 1);
    CHECK_THROWS_WITH(failing.solve_and_release(tiny), Catch::Contains("Cholesky factorisation"));
    CHECK_THROWS_WITH(failing.solve(), Catch::Contains("freed the statistics"));
  }
  SECTION("two threads give the same solution") {
    offline_accumulator threaded = accumulate(p.data, p.returns.values, p.steps, {}, 2);
    const Eigen::MatrixXd one = accumulator.solve().weights, two = threaded.solve().weights;
    CHECK((one - two).cwiseAbs().maxCoeff() <= 1e-12 * one.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("offline optimum: degenerate runs", "[offline]") {
  SECTION("only empty feature vectors: theta = 0") {
    offline_accumulator accumulator(10, 2);
    accumulator.add(sparse_features(10), Eigen::Vector2d(1.0, 2.0));
    const auto solution = accumulator.solve();
    CHECK(solution.weights.isZero(0));
    CHECK(solution.rank == 0);
    CHECK(accumulator.training_rmse(solution).isApprox(Eigen::Vector2d(1.0, 2.0)));
  }
  SECTION("one feature always on fits the mean") {
    offline_accumulator accumulator(3, 1);
    for (double g : {1.0, 2.0, 6.0}) accumulator.add(sparse_features(3, {1}), Eigen::Matrix<double, 1, 1>(g));
    const auto solution = accumulator.solve();
    CHECK(solution.weights(1, 0) == Approx(3.0).epsilon(1e-5));
    CHECK(solution.weights(0, 0) == 0.0);
    CHECK(accumulator.training_rmse(solution)[0] == Approx(std::sqrt(14.0 / 3.0)).epsilon(1e-6));
  }
}

TEST_CASE("offline optimum: bad input is rejected", "[offline]") {
  CHECK_THROWS_AS(offline_accumulator(0, 1), invalid_input);
  CHECK_THROWS_AS(offline_accumulator(5, 0), invalid_input);
  offline_accumulator accumulator(5, 2);
  CHECK_THROWS_WITH(accumulator.solve(), Catch::Contains("no steps"));
  const offline_solution<double> wrong{Eigen::MatrixXd::Zero(5, 3)};
  CHECK_THROWS_AS(accumulator.training_rmse(wrong), invalid_input);
  CHECK_THROWS_WITH(accumulator.add(sparse_features(6, {1}), Eigen::Vector2d(1, 2)),
                    Catch::Contains("dimension 6"));
  CHECK_THROWS_WITH(accumulator.add(sparse_features(5, {1}), Eigen::Vector3d(1, 2, 3)),
                    Catch::Contains("expected a vector of 2"));
  CHECK_THROWS_AS(accumulator.add(sparse_features(5, {1}), Eigen::Matrix2d::Identity()), invalid_input);
  CHECK_THROWS_WITH(accumulator.add(sparse_features(5, {1}), Eigen::Vector2d(1, std::nan(""))),
                    Catch::Contains("GVF 1 is not finite"));
  CHECK_THROWS_AS(
      accumulator.add(sparse_features(5, {1}), Eigen::Vector2d(std::numeric_limits<double>::infinity(), 0)),
      invalid_input);
  CHECK(accumulator.steps() == 0);  // nothing was added by the rejected calls
  accumulator.add(sparse_features(5, {1, 3}), Eigen::Vector2f(1.0f, 2.0f));
  CHECK(accumulator.steps() == 1);
  CHECK_THROWS_AS(accumulator.training_rmse(wrong), invalid_input);
  CHECK_THROWS_AS(accumulator.gram_count(5, 0), invalid_input);
  offline_options options;
  for (double ridge : {0.0, -1e-6, std::nan(""), std::numeric_limits<double>::infinity()}) {
    options.relative_ridge = ridge;
    CHECK_THROWS_WITH(accumulator.solve(options), Catch::Contains("relative_ridge"));
  }
  options.method = offline_method::min_norm;
  CHECK_NOTHROW(accumulator.solve(options));  // the ridge is not used
  CHECK_THROWS_AS(accumulator.set_threads(0), invalid_input);
  CHECK_THROWS_AS(accumulator.set_threads(offline_accumulator::max_threads() + 1), invalid_input);
  const sparse_features phi(5, {0});
  const offline_solution<double> solution = accumulator.solve();
  CHECK_THROWS_AS(solution.predict(sparse_features(4, {0})), invalid_input);
  Eigen::VectorXd out(3);
  CHECK_THROWS_AS(solution.predict(phi, out), invalid_input);
  // add_defined: sizes must agree.
  const run data = make_run(50, 3);
  const auto returns = nexting::eval::compute_returns(data.cumulants, data.gammas);
  offline_accumulator small(data.dimension, 5);
  std::vector<sparse_features> short_phis(data.phis.begin(), data.phis.begin() + 40);
  CHECK_THROWS_AS(nexting::eval::add_defined(small, short_phis, returns), invalid_input);
  CHECK(small.steps() == 0);
}

TEST_CASE("offline_accumulator checks its sizes before it allocates or divides by them", "[offline][errors]") {
  // sizeof(double) x 2^61 wraps to 0, which the batch size once divided by (SIGFPE).
  CHECK_THROWS_AS(offline_accumulator(1, std::size_t{1} << 61), invalid_input);
  CHECK_THROWS_WITH(offline_accumulator(1, std::size_t{1} << 61), Catch::Contains("Phi'G (features x GVFs): 1 x 2305843009213693952 values"));
  CHECK_THROWS_AS(offline_accumulator(1, std::size_t{1} << 60), invalid_input);
  CHECK_THROWS_AS(offline_accumulator(std::size_t{1} << 20, std::size_t{1} << 43), invalid_input);
}

TEST_CASE("training_rmse reports an overflow instead of a perfect fit", "[offline][errors]") {
  offline_accumulator acc(4, 1);
  for (std::uint32_t j = 0; j < 3; ++j)
    acc.add(sparse_features(4, {j, j + 1}), Eigen::VectorXd::Constant(1, 1e160));  // G^2 = inf
  const auto solution = acc.solve<double>({});
  CHECK_THROWS_AS(acc.training_rmse(solution), invalid_input);
  CHECK_THROWS_WITH(acc.training_rmse(solution), Catch::Contains("the training error of GVF 0 overflowed"));
}
