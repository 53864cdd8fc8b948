#include "nexting/gvf/horde.hpp"
#include "nexting/learn/gtd_lambda.hpp"
#include "nexting/learn/learner_bank.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "reference_td_lambda.hpp"
#include "smooth_stream.hpp"

using namespace nexting;
using nexting::testing::reference_td_lambda;
using nexting::testing::smooth_stream;

namespace {

using sensor_gvf = gvf<sensor_cumulant>;
using feature_gvf = gvf<feature_cumulant>;
// Runtime-chosen functions go through std::function: the horde then loops over one vector of them.
using function_gvf = gvf<function_cumulant<std::function<double(const observation&)>>,
                         state_gamma<std::function<double(const observation&)>>>;
using test_horde = horde<sensor_gvf, feature_gvf, function_gvf>;

const std::vector<double> paper_gammas = {0.0, 0.8, 0.95, 0.9875};

function_gvf power_gvf(double lambda, std::string name = "light-saturated") {
  // Like section 6: the product of two sensors until sensor 0 saturates, with γ = 0.1 there.
  return {{[](const observation& o) { return 4.0 * o.sensor(0) * o.sensor(3); }},
          {std::move(name), [](const observation& o) { return o.sensor(0) > 0.8 ? 0.1 : 0.95; }},
          lambda};
}

}  // namespace

TEST_CASE("a horde shares one trace between questions with the same gamma and lambda", "[horde]") {
  test_horde h(smooth_stream::sensor_count, 100);
  for (double gamma : paper_gammas)
    for (std::size_t s = 0; s < smooth_stream::sensor_count; ++s) h.add(sensor_gvf{{s}, {gamma}, 0.9});
  for (double gamma : paper_gammas)
    for (std::size_t j : {3u, 50u, 99u}) h.add(feature_gvf{{j}, {gamma}, 0.9});
  CHECK(h.size() == 4 * 4 + 4 * 3);
  CHECK(h.trace_groups().size() == 4);  // the paper's case: four timescales, four traces

  CHECK(h.add(power_gvf(0.9)) == 28);
  CHECK(h.add(power_gvf(0.9)) == 29);  // same γ-function name and λ: same trace
  CHECK(h.trace_groups().size() == 5);
  h.add(power_gvf(0.5));  // another λ
  h.add(power_gvf(0.9, "other"));  // another γ-function
  h.add(sensor_gvf{{0}, {0.95}, 0.5});  // same γ, another λ
  REQUIRE(h.trace_groups().size() == 8);
  CHECK(h.group_of()[28] == h.group_of()[29]);
  CHECK(h.group_of()[0] == h.group_of()[16]);  // sensor and feature GVFs at γ = 0 share a trace
  CHECK_FALSE(h.trace_groups()[h.group_of()[28]].constant_gamma.has_value());
  CHECK(h.trace_groups()[h.group_of()[4]] == trace_group::constant(0.8, 0.9));
}

TEST_CASE("a horde evaluates every cumulant and each trace's gamma from the next observation", "[horde]") {
  test_horde h(smooth_stream::sensor_count, 10);
  h.add(sensor_gvf{{2}, {0.5}, 0.9});
  h.add(feature_gvf{{7}, {0.5}, 0.9});
  h.add(power_gvf(0.9));
  h.add(feature_gvf{{8}, {0.0}, 0.9});
  Eigen::VectorXd sensors(4);
  sensors << 0.9, 0.1, 0.3, 0.5;
  const sparse_features phi(10, {7, 1});
  Eigen::VectorXd r, gammas;
  h.evaluate(observation{sensors, phi}, r, gammas);
  REQUIRE(r.size() == 4);
  CHECK(r[0] == 0.3);
  CHECK(r[1] == 1.0);
  CHECK(r[2] == Approx(4.0 * 0.9 * 0.5));
  CHECK(r[3] == 0.0);
  REQUIRE(gammas.size() == 3);
  CHECK(gammas[h.group_of()[0]] == 0.5);
  CHECK(gammas[h.group_of()[2]] == 0.1);  // sensor 0 is "saturated"
  CHECK(gammas[h.group_of()[3]] == 0.0);
}

TEST_CASE("a horde rejects bad questions and bad observations", "[horde][errors]") {
  test_horde h(4, 10);
  h.add(sensor_gvf{{0}, {0.5}, 0.9});
  CHECK_THROWS_WITH(h.add(sensor_gvf{{4}, {0.5}, 0.9}), Catch::Contains("sensor 4 is out of range for 4 sensors"));
  CHECK_THROWS_WITH(h.add(feature_gvf{{10}, {0.5}, 0.9}), Catch::Contains("feature 10 is out of range"));
  CHECK_THROWS_WITH(h.add(sensor_gvf{{0}, {1.5}, 0.9}), Catch::Contains("constant_gamma"));
  CHECK_THROWS_WITH(h.add(sensor_gvf{{0}, {0.5}, -0.1}), Catch::Contains("lambda"));
  CHECK(h.size() == 1);  // nothing was added
  CHECK(h.trace_groups().size() == 1);

  Eigen::VectorXd r, gammas;
  const sparse_features phi(10, {1});
  CHECK_THROWS_WITH(h.evaluate(observation{Eigen::VectorXd::Zero(3), phi}, r, gammas),
                    Catch::Contains("the observation has 3 sensors, expected 4"));
  CHECK_THROWS_WITH(h.evaluate(observation{Eigen::VectorXd::Zero(4), sparse_features(11)}, r, gammas),
                    Catch::Contains("features have dimension 11, expected 10"));

  h.add(function_gvf{{[](const observation& o) { return std::log(o.sensor(1)); }},
                     {"bad", [](const observation& o) { return o.sensor(2); }},
                     0.9});
  Eigen::VectorXd sensors(4);
  sensors << 0.0, 0.0, 0.5, 0.0;
  CHECK_THROWS_WITH(h.evaluate(observation{sensors, phi}, r, gammas),
                    Catch::Contains("the cumulant of GVF 1 is not finite"));
  sensors << 0.0, 1.0, 1.5, 0.0;
  CHECK_THROWS_WITH(h.evaluate(observation{sensors, phi}, r, gammas),
                    Catch::Contains("gamma function 'bad' returned 1.5"));
}

TEST_CASE("a horde's bank learns its questions exactly as the textbook TD(lambda)", "[horde][reference]") {
  smooth_stream stream(11);
  test_horde h(smooth_stream::sensor_count, stream.dimension());
  for (double gamma : paper_gammas) {
    for (std::size_t s = 0; s < smooth_stream::sensor_count; ++s) h.add(sensor_gvf{{s}, {gamma}, 0.9});
    h.add(feature_gvf{{stream.dimension() / 2}, {gamma}, 0.9});
  }
  h.add(power_gvf(0.9));
  const double alpha = 0.1 / static_cast<double>(stream.active_count());
  learner_bank<double> bank(h.feature_dimension(), h.trace_groups(), h.group_of(), td_lambda{alpha});
  REQUIRE(bank.size() == h.size());
  REQUIRE(bank.group_count() == 5);

  std::vector<double> lambdas(h.size(), 0.9);
  reference_td_lambda reference(stream.dimension(), lambdas, alpha);
  Eigen::VectorXd r, gammas;
  std::vector<double> r_ref(h.size()), gammas_ref(h.size());
  sparse_features phi;
  double worst = 0.0;
  for (int t = 0; t < 5000; ++t) {
    phi = stream.features();
    stream.advance();
    h.evaluate(observation{stream.sensors(), stream.features()}, r, gammas);
    bank.step(phi, stream.features(), r, gammas);
    for (std::size_t i = 0; i < h.size(); ++i) {
      r_ref[i] = r[static_cast<Eigen::Index>(i)];
      gammas_ref[i] = gammas[static_cast<Eigen::Index>(h.group_of()[i])];
    }
    reference.step(phi, stream.features(), r_ref, gammas_ref);
    for (std::size_t i = 0; i < h.size(); ++i) {
      const double ref = reference.predictions()[i];
      worst = std::max(worst, std::abs(bank.predictions()[static_cast<Eigen::Index>(i)] - ref) / std::max(1.0, std::abs(ref)));
    }
  }
  CHECK(worst <= 1e-9);
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto theta = bank.weights(i);
    for (std::size_t j = 0; j < stream.dimension(); ++j)
      REQUIRE(theta[static_cast<Eigen::Index>(j)] == Approx(reference.weights(i)[j]).epsilon(1e-9).margin(1e-12));
  }
}

namespace {
// The pen's actions as numbers, and two target policies that do not depend on the observation.
double always_forward(const observation&, std::size_t action) { return action == 0 ? 1.0 : 0.0; }
double half_left(const observation&, std::size_t action) { return action == 1 ? 0.5 : (action == 0 ? 0.5 : 0.0); }
using policy_function = double (*)(const observation&, std::size_t);
using off_policy_gvf = gvf<sensor_cumulant, constant_gamma, target_policy<policy_function>>;
}  // namespace

TEST_CASE("questions with target policies get traces of their own and rho from the action taken", "[horde][policy]") {
  horde<sensor_gvf, off_policy_gvf> h(3, 10);
  h.add(sensor_gvf{{0}, {0.9}, 0.5});                                        // on-policy: group 0
  h.add(off_policy_gvf{{1}, {0.9}, 0.5, {"forward", &always_forward}});      // same γ, λ; other π: group 1
  h.add(off_policy_gvf{{2}, {0.9}, 0.5, {"forward", &always_forward}});      // shares group 1
  h.add(off_policy_gvf{{2}, {0.9}, 0.5, {"half-left", &half_left}});         // group 2
  REQUIRE(h.trace_groups().size() == 3);
  CHECK(h.group_of() == std::vector<std::size_t>{0, 1, 1, 2});
  CHECK(h.off_policy());
  CHECK(h.policy_of_group(0).empty());
  CHECK(h.policy_of_group(1) == "forward");
  CHECK(h.policy_of_group(2) == "half-left");

  const Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.5);
  const observation now{x, sparse_features(10, {1, 2})};
  Eigen::VectorXf rhos;
  h.evaluate_rhos(now, behaviour_action{0, 0.8}, rhos);
  CHECK(rhos[0] == 1.0f);
  CHECK(rhos[1] == Approx(1.0 / 0.8));
  CHECK(rhos[2] == Approx(0.5 / 0.8));
  h.evaluate_rhos(now, behaviour_action{3, 0.05}, rhos);
  CHECK(rhos[1] == 0.0f);  // the target never takes action 3: the trace is cut
  CHECK(rhos[2] == 0.0f);

  CHECK_THROWS_WITH(h.evaluate_rhos(now, behaviour_action{0, 0.0}, rhos),
                    Catch::Contains("probability of the action taken must be in (0, 1], got 0"));
  CHECK_THROWS_WITH(h.evaluate_rhos(now, behaviour_action{0, 1.5}, rhos), Catch::Contains("got 1.5"));
  horde<off_policy_gvf> bad(3, 10);
  bad.add(off_policy_gvf{{1}, {0.9}, 0.5, {"broken", [](const observation&, std::size_t) { return 1.5; }}});
  CHECK_THROWS_WITH(bad.evaluate_rhos(now, behaviour_action{0, 0.5}, rhos),
                    Catch::Contains("target policy 'broken' gave probability 1.5 to action 0"));
  CHECK_THROWS_WITH(bad.add(off_policy_gvf{{1}, {0.9}, 0.5, {"", &always_forward}}),
                    Catch::Contains("a target policy needs a name"));

  // On-policy hordes give ρ ≡ 1, and any learner's bank can be made from a horde.
  horde<sensor_gvf> on(3, 10);
  on.add(sensor_gvf{{0}, {0.9}, 0.5});
  CHECK_FALSE(on.off_policy());
  on.evaluate_rhos(now, behaviour_action{2, 0.1}, rhos);
  CHECK(rhos.size() == 1);
  CHECK(rhos[0] == 1.0f);
  const learner_bank<float, gtd_lambda> bank(h.feature_dimension(), h.trace_groups(), h.group_of(),
                                             gtd_lambda(0.1, 0.01));
  CHECK(bank.size() == 4);
  CHECK(bank.group_count() == 3);
}

TEST_CASE("a subset of a horde holds its questions in order, each learning as in the whole", "[horde][shards]") {
  smooth_stream stream(7);
  test_horde h(smooth_stream::sensor_count, stream.dimension());
  for (double gamma : paper_gammas)
    for (std::size_t s = 0; s < smooth_stream::sensor_count; ++s) h.add(sensor_gvf{{s}, {gamma}, 0.9});
  h.add(power_gvf(0.9));
  for (std::size_t j : {3u, 50u}) h.add(feature_gvf{{j}, {0.8}, 0.9});
  const test_horde part = h.subset(14, 19);  // the last two at γ = 0.9875, the power GVF, two features
  REQUIRE(part.size() == 5);
  REQUIRE(part.trace_groups().size() == 3);
  for (std::size_t k = 0; k < part.size(); ++k)
    CHECK(part.trace_groups()[part.group_of()[k]] == h.trace_groups()[h.group_of()[14 + k]]);

  Eigen::VectorXd whole_r, whole_g, part_r, part_g;
  for (int t = 0; t < 50; ++t) {
    stream.advance();
    const observation next{stream.sensors(), stream.features()};
    h.evaluate(next, whole_r, whole_g);
    part.evaluate(next, part_r, part_g);
    for (std::size_t k = 0; k < part.size(); ++k) {
      CHECK(part_r[static_cast<Eigen::Index>(k)] == whole_r[static_cast<Eigen::Index>(14 + k)]);
      CHECK(part_g[static_cast<Eigen::Index>(part.group_of()[k])] ==
            whole_g[static_cast<Eigen::Index>(h.group_of()[14 + k])]);
    }
  }
  CHECK(h.subset(3, 3).size() == 0);
  CHECK(h.subset(0, h.size()).group_of() == h.group_of());
  CHECK_THROWS_WITH(h.subset(5, 4), Catch::Contains("the subset [5, 4) is out of range for 19 questions"));
  CHECK_THROWS_WITH(h.subset(0, 20), Catch::Contains("out of range"));
}
