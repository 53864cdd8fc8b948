#include <cmath>
#include <cstdio>
#include <nexting/nexting.hpp>
using namespace nexting;
struct x_is_high {  // the cumulant r_{t+1}: 1 when the next x is above 0.5
  double operator()(const observation& next) const { return next.sensor(0) > 0.5 ? 1.0 : 0.0; }
};

int main() {  // Predict "x is high" at two timescales from a tile-coded x = sin(0.05 t).
  using question = gvf<function_cumulant<x_is_high>>;
  tile_coder coder({{-1.0, 1.0}}, {tiling_spec::strip(8, 8, {0})});  // 8 tilings of 8 intervals
  horde<question> questions(1, coder.dimension());
  questions.add(question{{}, {0.9}, 0.9});   // γ = 0.9: about 10 steps ahead; λ = 0.9
  questions.add(question{{}, {0.99}, 0.9});  // γ = 0.99: about 100 steps ahead
  auto nexting = make_pipeline<float>(coder, questions, td_lambda{0.1 / coder.active_count()});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  nexting.start(x);
  for (int t = 1; t <= 20000; ++t) {
    x[0] = std::sin(0.05 * t);
    nexting.step(x);  // encode x, compute both cumulants, one TD(λ) step of both GVFs
  }
  std::printf("x = %.2f: r ahead, discounted over ~10 steps: %.2f, over ~100 steps: %.2f\n", x[0],
              nexting.predictions()[0], nexting.predictions()[1]);
}
