#pragma once
// How the tests compare a learner with its reference: each GVF's largest error over a run, relative to
// that GVF's own largest reference value.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace nexting::testing {

struct error_tracker {
  std::vector<double> max_error, max_reference;
  explicit error_tracker(std::size_t p) : max_error(p, 0.0), max_reference(p, 0.0) {}
  void add(std::size_t i, double value, double reference) {
    max_error[i] = std::max(max_error[i], std::abs(value - reference));
    max_reference[i] = std::max(max_reference[i], std::abs(reference));
  }
  /// The largest error of any GVF relative to that GVF's own scale over the run.
  double worst_relative() const {
    double worst = 0.0;
    for (std::size_t i = 0; i < max_error.size(); ++i)
      worst = std::max(worst, max_error[i] / std::max(max_reference[i], 1e-300));
    return worst;
  }
};

}  // namespace nexting::testing
