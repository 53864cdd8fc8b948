#pragma once
// What the dense textbook references share: φ as a dense 0/1 vector, and the dot product.

#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"

namespace nexting::testing {

/// x = φ as n dense values, 1 at the active features and 0 elsewhere (reusing x's memory).
inline void dense(const sparse_features& phi, std::vector<double>& x) {
  x.assign(phi.dimension(), 0.0);
  for (auto j : phi) x[j] = 1.0;
}

inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) sum += a[j] * b[j];
  return sum;
}

}  // namespace nexting::testing
