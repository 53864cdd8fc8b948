#include "nexting/critterbot/pen_policies.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "nexting/critterbot/sensors.hpp"

using nexting::critterbot::exploring_rule;
using nexting::critterbot::monte_carlo_returns;
using nexting::critterbot::pen_action;
using nexting::critterbot::pen_options;
using nexting::critterbot::pen_simulator;
namespace sensor = nexting::critterbot::index;

namespace {
// The cumulants of the tests: the raw Light0 reading / 1023 and IRDistance0 / 255.
void light_and_distance(const Eigen::VectorXd& raw, Eigen::VectorXd& out) {
  out.resize(2);
  out << raw[sensor::light] / 1023.0, raw[sensor::ir_distance] / 255.0;
}
}  // namespace

TEST_CASE("exploring_rule: the behaviour's own family, with bounded rho", "[pen_policies]") {
  pen_simulator sim(2);
  const double p = pen_options{}.random_action_probability;
  for (int t = 0; t < 3000; ++t) {
    sim.step();
    if (sim.cooling()) continue;
    for (double q : {0.0, 0.1, p}) {
      const exploring_rule pi{q};
      double total = 0.0;
      for (std::size_t a = 0; a < pen_simulator::action_count; ++a) {
        const auto action = static_cast<pen_action>(a);
        const double pi_a = pi.probability(sim.sensors(), action), mu = sim.behaviour_probability(action);
        total += pi_a;
        if (q == p) REQUIRE(pi_a == Approx(mu));  // the behaviour itself, while the motors are not cooling
        if (pi_a > 0) REQUIRE(pi_a / mu <= std::max(1.0 / (1 - p + p / 7), q / p) + 1e-12);
      }
      REQUIRE(total == Approx(1.0));
    }
  }
  // sample() draws each action with its probability.
  const exploring_rule pi{0.35};
  std::mt19937_64 rng(1);
  std::vector<double> counts(pen_simulator::action_count, 0.0);
  const int draws = 200000;
  for (int k = 0; k < draws; ++k)
    counts[static_cast<std::size_t>(pi.sample(sim.sensors(), static_cast<double>(rng() >> 11) * 0x1.0p-53))] += 1;
  for (std::size_t a = 0; a < pen_simulator::action_count; ++a)
    CHECK(counts[a] / draws == Approx(pi.probability(sim.sensors(), static_cast<pen_action>(a))).margin(0.005));
  CHECK_THROWS_WITH((exploring_rule{1.5}.validate()), Catch::Contains("exploration must be in [0, 1], got 1.5"));
}

TEST_CASE("monte_carlo_returns: the target policy's returns from a state, with their standard error", "[pen_policies]") {
  pen_simulator sim(4);
  for (int t = 0; t < 500; ++t) sim.step();
  while (sim.cooling()) sim.step();
  const std::string before = sim.save_state();
  const std::vector<double> gammas = {0.0, 0.8};
  const double p = pen_options{}.random_action_probability;
  const auto mc = monte_carlo_returns(sim, exploring_rule{p}, light_and_distance, gammas, 400, 40, 100);
  CHECK(sim.save_state() == before);  // the simulator is not changed
  REQUIRE(mc.size() == 2);
  CHECK(mc[1].standard_error > 0.0);
  // Reproducible from the seed.
  const auto again = monte_carlo_returns(sim, exploring_rule{p}, light_and_distance, gammas, 400, 40, 100);
  CHECK(again[1].mean == mc[1].mean);

  // With q = p the target is the behaviour: its returns from the same state, following the behaviour's
  // own choices with other noise, estimate the same value.
  double sum = 0.0, sum_squares = 0.0;
  const int copies = 400;
  Eigen::VectorXd c(2);  // sized once (GCC 12 warns, wrongly, of a use after free when it is resized in the loop)
  for (int k = 0; k < copies; ++k) {
    pen_simulator copy = sim;
    copy.reseed(10000 + static_cast<std::uint64_t>(k));
    double g = 0.0, discount = 1.0;
    for (int h = 0; h < 40; ++h) {
      light_and_distance(copy.step(), c);
      g += discount * c[1];
      discount *= 0.8;
    }
    sum += g;
    sum_squares += g * g;
  }
  const double mean = sum / copies, se = std::sqrt((sum_squares / copies - mean * mean) / copies);
  CHECK(std::abs(mean - mc[1].mean) < 4 * (se + mc[1].standard_error));

  // A policy that never explores differs from one that always does.
  const auto never = monte_carlo_returns(sim, exploring_rule{0.0}, light_and_distance, gammas, 50, 40, 7);
  const auto always = monte_carlo_returns(sim, exploring_rule{1.0}, light_and_distance, gammas, 50, 40, 7);
  CHECK(std::abs(never[1].mean - always[1].mean) > 4 * (never[1].standard_error + always[1].standard_error));
  CHECK_THROWS_WITH(monte_carlo_returns(sim, exploring_rule{0.0}, light_and_distance, gammas, 1, 40, 7),
                    Catch::Contains("at least 2 roll-outs"));
}
