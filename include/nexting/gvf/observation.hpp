#pragma once
// What a GVF's cumulant and γ-function see at time t+1: the sensor readings, the same readings as the
// tile coder scaled them to [0, 1] (its only normalisation), and the feature vector φ_{t+1} computed
// from them.

#include <Eigen/Core>
#include <cstddef>

#include "nexting/features/sparse_features.hpp"

namespace nexting {

struct observation {
  /// Readings as given, with their scaled form the same vector (no coder involved).
  observation(const Eigen::Ref<const Eigen::VectorXd>& sensors, const sparse_features& features)
      : sensors(sensors), scaled_sensors(sensors), features(features) {}
  /// Readings as given and as the tile coder scaled them (same size).
  observation(const Eigen::Ref<const Eigen::VectorXd>& sensors, const Eigen::Ref<const Eigen::VectorXd>& scaled,
              const sparse_features& features)
      : sensors(sensors), scaled_sensors(scaled), features(features) {}

  Eigen::Ref<const Eigen::VectorXd> sensors;
  Eigen::Ref<const Eigen::VectorXd> scaled_sensors;
  const sparse_features& features;

  /// The reading of sensor i.
  double sensor(std::size_t i) const { return sensors[static_cast<Eigen::Index>(i)]; }
  /// Sensor i mapped from its range to [0, 1] by the tile coder (NaN for an input the coder does not tile).
  double scaled(std::size_t i) const { return scaled_sensors[static_cast<Eigen::Index>(i)]; }
  /// φ(j) as 0 or 1.
  double feature(std::size_t j) const { return features.contains(j) ? 1.0 : 0.0; }
};

}  // namespace nexting
