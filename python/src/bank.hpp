#pragma once
// The learner bank as Python sees it: the C++ bank, its φ buffers, and a lock (steps run without the
// GIL). Shared by learn.cpp, which binds it, and horde.cpp, whose run() steps it.

#include "common.hpp"
#include "nexting/learn/learner_bank.hpp"

namespace nexting::python {

template <class Scalar>
struct py_bank {
  using vector = typename learner_bank<Scalar>::vector;

  learner_bank<Scalar> bank;
  sparse_features phi, phi_next;
  std::mutex busy;

  explicit py_bank(learner_bank<Scalar> b)
      : bank(std::move(b)), phi(bank.feature_dimension()), phi_next(bank.feature_dimension()) {}

  bool needs_gammas() const {
    for (std::size_t g = 0; g < bank.group_count(); ++g)
      if (!bank.group(g).constant_gamma) return true;
    return false;
  }

  /// Checks γ_{t+1} of every group over a T×G table as the bank's step() would, before any step is
  /// taken, so that a batch either runs whole or not at all.
  void check_gamma_table(const Scalar* gammas, std::size_t steps) const {
    const std::size_t groups = bank.group_count();
    for (std::size_t t = 0; t < steps; ++t)
      for (std::size_t g = 0; g < groups; ++g) {
        const double gamma = static_cast<double>(gammas[t * groups + g]);
        detail::require(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0, "gammas: gamma_{t+1} of trace group ", g,
                        " at step ", t, " must be a finite number in [0, 1], got ", gamma);
        const auto& constant = bank.group(g).constant_gamma;
        detail::require(!constant || gamma == static_cast<double>(static_cast<Scalar>(*constant)), "gammas: trace group ",
                        g, " has constant gamma ", constant.value_or(0.0), " but step ", t, " gives ", gamma);
      }
  }
};

/// GVF indices to record (default: all), checked against P.
inline std::vector<std::size_t> record_list(const py::object& record, std::size_t p) {
  std::vector<std::size_t> out;
  if (record.is_none()) {
    out.resize(p);
    for (std::size_t i = 0; i < p; ++i) out[i] = i;
    return out;
  }
  index_array indices(record, "record");
  indices.require_ndim(1);
  auto values = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(indices.array());
  for (py::ssize_t k = 0; k < values.shape(0); ++k) {
    const std::int64_t i = values.at(k);
    detail::require(i >= 0 && static_cast<std::size_t>(i) < p, "record: GVF index ", i, " at position ", k,
                    " is out of range for ", p, " GVFs");
    out.push_back(static_cast<std::size_t>(i));
  }
  return out;
}

}  // namespace nexting::python
