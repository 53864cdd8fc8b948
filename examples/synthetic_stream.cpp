// A small nexting example on a synthetic stream: a robot circles a pen once every 40 s (400 steps of
// 100 ms) past a lamp. It learns to predict its light sensor and a distance sensor at the paper's four
// timescales, then compares each prediction with the return it was trying to anticipate.
//
//   synthetic_stream [--steps N] [--seed S]
//
// The paper's full experiment is apps/critterbot_nexting; this one shows the library end to end in
// a few seconds.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nexting/nexting.hpp>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr double pi = 3.14159265358979323846;
const double gammas[] = {0.0, 0.8, 0.95, 0.9875};  // about 0.1, 0.5, 2 and 8 seconds
const char* horizon[] = {"0.1 s", "0.5 s", "2 s", "8 s"};

struct options {
  long steps = 30000;
  unsigned long seed = 1;
};

[[noreturn]] void usage(const char* problem) {
  std::fprintf(stderr, "synthetic_stream: %s\nusage: synthetic_stream [--steps N] [--seed S]\n", problem);
  std::exit(2);
}

long parse_positive(const char* text, const char* flag) {
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || value <= 0) usage((std::string(flag) + " needs a positive integer").c_str());
  return value;
}

options parse(int argc, char** argv) {
  options o;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--steps") == 0 && has_value)
      o.steps = parse_positive(argv[++i], "--steps");
    else if (std::strcmp(argv[i], "--seed") == 0 && has_value)
      o.seed = static_cast<unsigned long>(parse_positive(argv[++i], "--seed"));
    else
      usage((std::string("unknown or incomplete argument '") + argv[i] + "'").c_str());
  }
  if (o.steps < 1000) usage("--steps must be at least 1000");
  return o;
}

// Sensors: light (saturating near the lamp), a wall distance, and a compass (cos, sin of the heading).
class circling_robot {
 public:
  explicit circling_robot(unsigned long seed) : rng_(seed) {}
  Eigen::VectorXd observe(long t) {
    std::normal_distribution<double> noise(0.0, 0.02);
    const double phase = 2.0 * pi * (static_cast<double>(t) / 400.0) + 0.05 * std::sin(0.013 * t);
    const double to_lamp = std::remainder(phase - pi / 2.0, 2.0 * pi);
    Eigen::VectorXd s(4);
    s << std::min(1.0, 0.1 + 1.4 * std::exp(-to_lamp * to_lamp / 0.15) + noise(rng_)),
        0.5 + 0.3 * std::sin(2.0 * phase) + noise(rng_), std::cos(phase), std::sin(phase);
    return s;
  }

 private:
  std::mt19937_64 rng_;
};

void progress(long done, long total, double seconds) {
  const int width = 40, filled = static_cast<int>(width * done / total);
  std::fprintf(stderr, "\r[%.*s%*s] %3ld%%  %.0f steps/s", filled, "########################################",
               width - filled, "", 100 * done / total, done / std::max(seconds, 1e-9));
}

}  // namespace

int main(int argc, char** argv) {
  const options opt = parse(argc, argv);
  using namespace nexting;

  runtime_tile_coder coder({{0.0, 1.0}, {0.0, 1.0}, {-1.0, 1.0}, {-1.0, 1.0}},
                           {tiling_spec::strip(8, 8, {0, 1, 2, 3}), tiling_spec::joint(8, 8, {{2, 3}})}, {opt.seed});
  using sensor_gvf = gvf<sensor_cumulant>;
  horde<sensor_gvf> questions(4, coder.dimension());
  for (std::size_t sensor : {0u, 1u})
    for (double gamma : gammas) questions.add(sensor_gvf{{sensor}, {gamma}, 0.9});
  learner_bank<float> bank = questions.make_bank<float>(td_lambda{0.1 / coder.active_count()});
  std::printf("nexting %s synthetic stream: %zu features (%zu active), %zu GVFs, %ld steps\n", NEXTING_VERSION_STRING,
              coder.dimension(), coder.active_count(), bank.size(), opt.steps);

  circling_robot robot(opt.seed);
  sparse_features phi, phi_next;
  Eigen::VectorXf r, next_gammas;
  std::vector<double> light(opt.steps), distance(opt.steps);
  std::vector<std::vector<float>> prediction(bank.size(), std::vector<float>(opt.steps));
  coder.encode(robot.observe(0), phi);
  const auto start = std::chrono::steady_clock::now();
  double learning_seconds = 0.0;
  for (long t = 0; t < opt.steps; ++t) {
    const Eigen::VectorXd next = robot.observe(t + 1);
    coder.encode(next, phi_next);
    questions.evaluate(observation{next, phi_next}, r, next_gammas);
    const auto before = std::chrono::steady_clock::now();
    bank.step(phi, phi_next, r, next_gammas);
    learning_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    // r_{t+1}, and v_{t+1} = φ_{t+1}ᵀθ_{t+1}: the prediction made at t+1 of the return G_{t+1}.
    light[t] = next[0];
    distance[t] = next[1];
    if (t + 1 < opt.steps)
      for (std::size_t i = 0; i < bank.size(); ++i) prediction[i][t + 1] = bank.predictions()[i];
    std::swap(phi, phi_next);
    if (t % 1000 == 0 || t + 1 == opt.steps)
      progress(t + 1, opt.steps, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::fprintf(stderr, "\n");

  // Returns G_t = r_{t+1} + γ G_{t+1}, backwards; the last steps, where the truncated sum is not yet
  // accurate to 1e-3 of the signal range, are left out of the error figures.
  const long tail = static_cast<long>(std::ceil(std::log(1e-3) / std::log(gammas[3])));
  const long from = opt.steps * 4 / 5, to = opt.steps - tail;
  std::printf("\nNormalised RMSE of each prediction against its return, steps %ld-%ld (lower is better):\n", from, to);
  std::printf("  %-10s %-8s %10s %12s\n", "signal", "horizon", "RMSE*(1-g)", "corr");
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const std::vector<double>& signal = i < 4 ? light : distance;
    const double gamma = gammas[i % 4];
    std::vector<double> ret(opt.steps);
    double g = 0.0;
    for (long t = opt.steps - 1; t >= 0; --t) ret[t] = g = signal[t] + gamma * g;
    double se = 0.0, sp = 0.0, sr = 0.0, spp = 0.0, srr = 0.0, spr = 0.0;
    const long count = to - from;
    for (long t = from; t < to; ++t) {
      const double p = prediction[i][t], y = ret[t];
      se += (p - y) * (p - y);
      sp += p, sr += y, spp += p * p, srr += y * y, spr += p * y;
    }
    const double corr = (count * spr - sp * sr) / std::sqrt((count * spp - sp * sp) * (count * srr - sr * sr));
    std::printf("  %-10s %-8s %10.4f %12.3f\n", i < 4 ? "light" : "distance", horizon[i % 4],
                std::sqrt(se / count) * (1.0 - gamma), corr);
  }

  std::printf("\nOne loop of the pen near the end: light, its 8-s return and the 8-s prediction (both x(1-g)):\n");
  std::vector<double> ret8(opt.steps);
  double g = 0.0;
  for (long t = opt.steps - 1; t >= 0; --t) ret8[t] = g = light[t] + gammas[3] * g;
  for (long t = to - 400; t < to; t += 20) {
    const double y = ret8[t] * (1 - gammas[3]), p = prediction[3][t] * (1 - gammas[3]);
    std::printf("  t=%6.1fs light %.2f  return %.2f  predicted %.2f  |%-*s|\n", t / 10.0, light[t], y, p, 30,
                std::string(static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * 30), '*').c_str());
  }
  std::printf("\nlearning: %.2f us per step (mean over %ld steps, %zu GVFs)\n", 1e6 * learning_seconds / opt.steps,
              opt.steps, bank.size());
  return 0;
}
