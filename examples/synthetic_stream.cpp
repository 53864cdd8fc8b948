// A robot circles a pen once every 40 s (400 steps of 100 ms) past a lamp. One pipeline learns to
// predict its light and a wall distance at the paper's four timescales; then each prediction is
// compared with the return it anticipates.   synthetic_stream [steps, default 30000]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nexting/nexting.hpp>
#include <random>
#include <string>
#include <vector>
using namespace nexting;

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::stol(argv[1]) : 30000;
  if (steps < 1000) return std::fprintf(stderr, "synthetic_stream: steps must be at least 1000\n"), 2;
  const double gammas[] = {0.0, 0.8, 0.95, 0.9875};  // about 0.1, 0.5, 2 and 8 seconds
  const char* horizon[] = {"0.1 s", "0.5 s", "2 s", "8 s"};

  // Light (saturating near the lamp), a wall distance and a compass (cos, sin of the heading).
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.02);
  const auto observe = [&](long t) {
    const double phase = 2.0 * M_PI * (static_cast<double>(t) / 400.0) + 0.05 * std::sin(0.013 * t);
    const double to_lamp = std::remainder(phase - M_PI / 2.0, 2.0 * M_PI);
    Eigen::VectorXd s(4);
    s << std::min(1.0, 0.1 + 1.4 * std::exp(-to_lamp * to_lamp / 0.15) + noise(rng)),
        0.5 + 0.3 * std::sin(2.0 * phase) + noise(rng), std::cos(phase), std::sin(phase);
    return s;
  };

  tile_coder coder({{0.0, 1.0}, {0.0, 1.0}, {-1.0, 1.0}, {-1.0, 1.0}},
                           {tiling_spec::strip(8, 8, {0, 1, 2, 3}), tiling_spec::joint(8, 8, {{2, 3}})}, {1});
  using sensor_gvf = gvf<sensor_cumulant>;
  horde<sensor_gvf> questions(4, coder.dimension());
  for (std::size_t sensor : {0u, 1u})
    for (double gamma : gammas) questions.add(sensor_gvf{{sensor}, {gamma}, 0.9});
  auto nexting = make_pipeline<float>(coder, questions, td_lambda{0.1 / coder.active_count()});
  std::printf("%zu features (%zu active), %zu GVFs, %ld steps\n", coder.dimension(), coder.active_count(),
              nexting.learner().size(), steps);

  // Row t: the signals r_{t+1} and the predictions v_t made at t (of the return G_t = Σ γ^k r_{t+k+1}).
  std::vector<Eigen::VectorXd> signal(steps);
  std::vector<Eigen::VectorXf> prediction(steps, Eigen::VectorXf::Zero(8));
  nexting.start(observe(0));
  const auto start = std::chrono::steady_clock::now();
  for (long t = 0; t < steps; ++t) {
    signal[t] = observe(t + 1);
    nexting.step(signal[t]);  // encode, the 8 cumulants, one TD(λ) step of every GVF
    if (t + 1 < steps) prediction[t + 1] = nexting.predictions();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Over the last fifth, leaving out the steps whose truncated 8-s return is not yet within 1e-3.
  const long to = steps - static_cast<long>(std::ceil(std::log(1e-3) / std::log(gammas[3]))), from = steps * 4 / 5;
  std::printf("Normalised RMSE against the return, steps %ld-%ld:\n  %-9s %-6s %10s\n", from, to, "signal",
              "horizon", "RMSE*(1-g)");
  for (int i = 0; i < 8; ++i) {
    const double gamma = gammas[i % 4];
    std::vector<double> ret(steps + 1, 0.0);  // G_t = r_{t+1} + γ G_{t+1}, backwards
    for (long t = steps - 1; t >= 0; --t) ret[t] = signal[t][i / 4] + gamma * ret[t + 1];
    double se = 0.0;
    for (long t = from; t < to; ++t) se += std::pow(prediction[t][i] - ret[t], 2);
    std::printf("  %-9s %-6s %10.4f\n", i < 4 ? "light" : "distance", horizon[i % 4],
                std::sqrt(se / static_cast<double>(to - from)) * (1.0 - gamma));
  }
  std::printf("%.2f us per step (encode, questions and learning; mean of %ld)\n", 1e6 * seconds / steps, steps);
}
