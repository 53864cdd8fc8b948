#pragma once
// What a GVF's cumulant and γ-function see at time t+1: the raw sensor readings and the feature
// vector φ_{t+1} computed from them.

#include <Eigen/Core>
#include <cstddef>

#include "nexting/features/sparse_features.hpp"

namespace nexting {

struct observation {
  Eigen::Ref<const Eigen::VectorXd> sensors;
  const sparse_features& features;

  /// The reading of sensor i.
  double sensor(std::size_t i) const { return sensors[static_cast<Eigen::Index>(i)]; }
  /// φ(j) as 0 or 1.
  double feature(std::size_t j) const { return features.contains(j) ? 1.0 : 0.0; }
};

}  // namespace nexting
