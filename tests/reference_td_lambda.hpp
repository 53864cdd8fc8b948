#pragma once
// The textbook implementation the learner bank is held to: for every GVF its own dense weight vector
// θ^i ∈ R^n and dense eligibility trace e^i ∈ R^n, updated literally by the paper's equations 3 and 4
// with section 6's state-dependent γ, and off-policy per-decision weighting by ρ^i_t (ρ ≡ 1 on-policy):
//
//   e^i_t     = ρ^i_t (γ^i_t λ^i e^i_{t−1} + φ_t)
//   δ^i_t     = r^i_{t+1} + γ^i_{t+1} φ_{t+1}ᵀθ^i_t − φ_tᵀθ^i_t
//   θ^i_{t+1} = θ^i_t + α δ^i_t e^i_t
//
// With the α-bound (Dabney & Barto 2012) each GVF's step size is, after the trace's update,
//
//   α^i_t = min(α^i_{t−1}, 1 / |e^iᵀ_t (γ^i_{t+1} φ_{t+1} − φ_t)|),   α^i_{−1} = α.
//
// O(n × P) per step, with no sharing and no cleverness. The tests use it in double precision; the
// benchmarks time it in both precisions as the baseline.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"

namespace nexting::testing {

template <class Scalar>
class basic_reference_td_lambda {
 public:
  basic_reference_td_lambda(std::size_t n, std::vector<double> lambdas, double alpha, bool alpha_bound = false)
      : n_(n), alpha_bound_(alpha_bound), lambda_(std::move(lambdas)), dense_(n, 0.0), dense_next_(n, 0.0) {
    const std::size_t p = lambda_.size();
    alpha_.assign(p, alpha);
    theta_.assign(p, std::vector<Scalar>(n, 0.0));
    trace_.assign(p, std::vector<Scalar>(n, 0.0));
    gamma_t_.assign(p, 0.0);
    predictions_.assign(p, 0.0);
    td_errors_.assign(p, 0.0);
  }

  /// r, gamma_next and rho hold r^i_{t+1}, γ^i_{t+1} and ρ^i_t for every GVF i (no rho: ρ ≡ 1).
  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next, const std::vector<double>& rho = {}) {
    std::vector<Scalar>& dense = dense_;
    std::vector<Scalar>& dense_next = dense_next_;
    std::fill(dense.begin(), dense.end(), Scalar(0));
    std::fill(dense_next.begin(), dense_next.end(), Scalar(0));
    for (auto j : phi) dense[j] = 1;
    for (auto j : phi_next) dense_next[j] = 1;
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<Scalar>& theta = theta_[i];
      std::vector<Scalar>& e = trace_[i];
      const auto rho_t = static_cast<Scalar>(rho.empty() ? 1.0 : rho[i]);
      const auto decay = static_cast<Scalar>(gamma_t_[i] * lambda_[i]);
      for (std::size_t j = 0; j < n_; ++j) e[j] = rho_t * (decay * e[j] + dense[j]);
      Scalar v = 0, v_next = 0;
      for (std::size_t j = 0; j < n_; ++j) {
        v += dense[j] * theta[j];
        v_next += dense_next[j] * theta[j];
      }
      const Scalar delta = static_cast<Scalar>(r[i]) + static_cast<Scalar>(gamma_next[i]) * v_next - v;
      if (alpha_bound_) {
        double slope = 0.0;
        for (std::size_t j = 0; j < n_; ++j) slope += e[j] * (gamma_next[i] * dense_next[j] - dense[j]);
        if (std::abs(slope) > 0.0) alpha_[i] = std::min(alpha_[i], 1.0 / std::abs(slope));
      }
      const Scalar step = static_cast<Scalar>(alpha_[i]) * delta;
      for (std::size_t j = 0; j < n_; ++j) theta[j] += step * e[j];
      Scalar v_after = 0;
      for (std::size_t j = 0; j < n_; ++j) v_after += dense_next[j] * theta[j];
      td_errors_[i] = delta;
      predictions_[i] = v_after;
      gamma_t_[i] = gamma_next[i];
    }
  }

  const std::vector<Scalar>& weights(std::size_t i) const { return theta_[i]; }
  const std::vector<Scalar>& trace(std::size_t i) const { return trace_[i]; }
  const std::vector<double>& predictions() const { return predictions_; }
  const std::vector<double>& td_errors() const { return td_errors_; }
  double step_size(std::size_t i) const { return alpha_[i]; }

 private:
  std::size_t n_;
  bool alpha_bound_;
  std::vector<double> alpha_, lambda_;
  std::vector<Scalar> dense_, dense_next_;
  std::vector<std::vector<Scalar>> theta_, trace_;
  std::vector<double> gamma_t_, predictions_, td_errors_;
};

using reference_td_lambda = basic_reference_td_lambda<double>;

}  // namespace nexting::testing
