#pragma once
// A smooth random observation stream for the tests: four sensors that drift like a robot's (slow
// sinusoids plus a bounded random walk), tile-coded with strip and joint tilings. From one step to the
// next only some of the active features change, as on the robot.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

#include "nexting/features/tile_coder.hpp"

namespace nexting::testing {

class smooth_stream {
 public:
  static constexpr std::size_t sensor_count = 4;

  explicit smooth_stream(std::uint64_t seed, tile_coder_options options = {})
      : rng_(seed),
        coder_(std::vector<input_range>(sensor_count, input_range{0.0, 1.0}),
               {tiling_spec::strip(6, 4, {0, 1, 2, 3}), tiling_spec::joint(4, 2, {{0, 1}, {1, 2}, {2, 3}})},
               with_seed(options, seed)),
        sensors_(Eigen::VectorXd::Zero(sensor_count)),
        walk_(Eigen::VectorXd::Zero(sensor_count)) {
    advance();
  }

  /// Moves to the next observation.
  void advance() {
    std::normal_distribution<double> noise(0.0, 0.02);
    ++t_;
    for (std::size_t k = 0; k < sensor_count; ++k) {
      walk_[k] = 0.98 * walk_[k] + noise(rng_);
      const double wave = 0.5 + 0.35 * std::sin(0.05 * (k + 1) * t_ + k);
      sensors_[k] = std::min(1.0, std::max(0.0, wave + walk_[k]));
    }
    coder_.encode(sensors_, features_);
  }

  const Eigen::VectorXd& sensors() const { return sensors_; }
  const sparse_features& features() const { return features_; }
  std::size_t dimension() const { return coder_.dimension(); }
  std::size_t active_count() const { return coder_.active_count(); }

 private:
  static tile_coder_options with_seed(tile_coder_options options, std::uint64_t seed) {
    options.seed = seed;
    return options;
  }

  std::mt19937_64 rng_;
  tile_coder coder_;
  Eigen::VectorXd sensors_, walk_;
  sparse_features features_;
  long t_ = 0;
};

}  // namespace nexting::testing
