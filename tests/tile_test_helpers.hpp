#pragma once
// Small helpers shared by the tile-coder tests.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "nexting/features/tiling.hpp"

namespace nexting::testing {

inline tile_coder_options make_options(std::uint64_t seed, bool bias = true, std::size_t hash_memory = 0) {
  return tile_coder_options{seed, bias, hash_memory};
}

/// An observation from a list of values.
inline Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) x[i++] = v;
  return x;
}

}  // namespace nexting::testing
