#pragma once
// The textbook TD(λ) with replacing traces (Singh & Sutton 1996), per GVF, dense, with per-decision ρ:
//
//   e^i_t(j)  = ρ^i_t                         if φ_t(j) = 1
//   e^i_t(j)  = ρ^i_t γ^i_t λ^i e^i_{t−1}(j)    otherwise
//   δ^i_t     = r^i_{t+1} + γ^i_{t+1} φ_{t+1}ᵀθ^i_t − φ_tᵀθ^i_t
//   θ^i_{t+1} = θ^i_t + α δ^i_t e^i_t
//
// and optionally the α-bound of reference_td_lambda.hpp.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"
#include "reference_dense.hpp"

namespace nexting::testing {

class reference_replacing_td_lambda {
 public:
  reference_replacing_td_lambda(std::size_t n, std::vector<double> lambdas, double alpha, bool alpha_bound = false)
      : n_(n), alpha_bound_(alpha_bound), alpha_(lambdas.size(), alpha), lambda_(std::move(lambdas)), theta_(lambda_.size(), std::vector<double>(n, 0.0)),
        trace_(theta_), gamma_t_(lambda_.size(), 0.0), predictions_(lambda_.size(), 0.0), td_errors_(lambda_.size(), 0.0) {}

  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next, const std::vector<double>& rho) {
    dense(phi, x_);
    dense(phi_next, x_next_);
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<double>& theta = theta_[i];
      std::vector<double>& e = trace_[i];
      for (std::size_t j = 0; j < n_; ++j) e[j] = x_[j] == 1.0 ? rho[i] : rho[i] * gamma_t_[i] * lambda_[i] * e[j];
      const double delta = r[i] + gamma_next[i] * dot(theta, x_next_) - dot(theta, x_);
      if (alpha_bound_) {
        double slope = 0.0;
        for (std::size_t j = 0; j < n_; ++j) slope += e[j] * (gamma_next[i] * x_next_[j] - x_[j]);
        if (std::abs(slope) > 0.0) alpha_[i] = std::min(alpha_[i], 1.0 / std::abs(slope));
      }
      for (std::size_t j = 0; j < n_; ++j) theta[j] += alpha_[i] * delta * e[j];
      td_errors_[i] = delta;
      predictions_[i] = dot(theta, x_next_);
      gamma_t_[i] = gamma_next[i];
    }
  }

  const std::vector<double>& weights(std::size_t i) const { return theta_[i]; }
  const std::vector<double>& predictions() const { return predictions_; }
  const std::vector<double>& td_errors() const { return td_errors_; }

 private:
  std::size_t n_;
  std::vector<double> x_, x_next_;  // φ_t and φ_{t+1}, dense
  bool alpha_bound_;
  std::vector<double> alpha_, lambda_;
  std::vector<std::vector<double>> theta_, trace_;
  std::vector<double> gamma_t_, predictions_, td_errors_;
};

}  // namespace nexting::testing
