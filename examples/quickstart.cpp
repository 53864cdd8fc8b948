// The README's example: predict a signal at two timescales from tile-coded observations.
#include <cmath>
#include <cstdio>
#include <nexting/nexting.hpp>

int main() {
  using namespace nexting;
  runtime_tile_coder coder({{-1.0, 1.0}}, {tiling_spec::strip(8, 8, {0})});  // one input in [-1, 1]
  learner_bank<float> bank(coder.dimension(), {trace_group::constant(0.9, 0.9), trace_group::constant(0.99, 0.9)},
                           {0, 1}, td_lambda{0.1 / coder.active_count()});
  Eigen::VectorXd x(1);
  sparse_features phi, phi_next;
  coder.encode(x.setConstant(std::sin(0.0)), phi);
  for (int t = 1; t <= 20000; ++t) {
    coder.encode(x.setConstant(std::sin(0.05 * t)), phi_next);  // the robot's next observation
    const float r = static_cast<float>(x[0] > 0.5);                 // what we predict: "x is high"
    bank.step(phi, phi_next, Eigen::Vector2f(r, r));                // TD(lambda) for both GVFs
    std::swap(phi, phi_next);
  }
  std::printf("x = %.2f: discounted sum of r ahead, ~10 steps: %.2f, ~100 steps: %.2f\n", x[0], bank.predictions()[0],
              bank.predictions()[1]);
}
