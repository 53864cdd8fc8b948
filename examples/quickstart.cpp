#include <cmath>
#include <cstdio>
#include <nexting/nexting.hpp>
using namespace nexting;

int main() {  // Predict "x is high" at two timescales from a tile-coded x = sin(0.05 t).
  runtime_tile_coder coder({{-1.0, 1.0}}, {tiling_spec::strip(8, 8, {0})});  // 8 tilings of 8 intervals
  learner_bank<float> bank(coder.dimension(), {trace_group::constant(0.9, 0.9), trace_group::constant(0.99, 0.9)},
                           {0, 1}, td_lambda{0.1 / coder.active_count()});  // GVF 0: γ = 0.9, GVF 1: γ = 0.99
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  sparse_features phi = coder.encode(x), phi_next;
  for (int t = 1; t <= 20000; ++t) {
    x[0] = std::sin(0.05 * t);
    coder.encode(x, phi_next);                    // φ_{t+1}
    const float r = x[0] > 0.5 ? 1.0f : 0.0f;     // the cumulant r_{t+1} of both GVFs
    bank.step(phi, phi_next, Eigen::Vector2f(r, r));  // one TD(λ) step of every GVF
    std::swap(phi, phi_next);
  }
  std::printf("x = %.2f: r ahead, discounted over ~10 steps: %.2f, over ~100 steps: %.2f\n", x[0],
              bank.predictions()[0], bank.predictions()[1]);
}
