#pragma once
// The textbook emphatic TD(λ) (Sutton, Mahmood & White, JMLR 2016, with a constant interest i) that the
// learner bank is held to: for every GVF its own dense θ^i and e^i, and its own followon trace F^i and
// emphasis M^i, updated literally:
//
//   F^i_t     = ρ^i_{t−1} γ^i_t F^i_{t−1} + i,        F^i_{−1} = 0
//   M^i_t     = λ^i i + (1 − λ^i) F^i_t
//   e^i_t     = ρ^i_t (γ^i_t λ^i e^i_{t−1} + M^i_t φ_t)
//   δ^i_t     = r^i_{t+1} + γ^i_{t+1} φ_{t+1}ᵀθ^i_t − φ_tᵀθ^i_t
//   θ^i_{t+1} = θ^i_t + α δ^i_t e^i_t
//
// O(n × P) per step, in double precision.

#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"

namespace nexting::testing {

class reference_emphatic_td_lambda {
 public:
  reference_emphatic_td_lambda(std::size_t n, std::vector<double> lambdas, double alpha, double interest = 1.0)
      : n_(n), alpha_(alpha), interest_(interest), lambda_(std::move(lambdas)), dense_(n), dense_next_(n) {
    const std::size_t p = lambda_.size();
    theta_.assign(p, std::vector<double>(n, 0.0));
    trace_.assign(p, std::vector<double>(n, 0.0));
    gamma_t_.assign(p, 0.0);
    rho_previous_.assign(p, 0.0);
    followon_.assign(p, 0.0);
    predictions_.assign(p, 0.0);
    td_errors_.assign(p, 0.0);
  }

  /// r, gamma_next and rho hold r^i_{t+1}, γ^i_{t+1} and ρ^i_t for every GVF i (no rho: ρ ≡ 1).
  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next, const std::vector<double>& rho = {}) {
    std::fill(dense_.begin(), dense_.end(), 0.0);
    std::fill(dense_next_.begin(), dense_next_.end(), 0.0);
    for (auto j : phi) dense_[j] = 1.0;
    for (auto j : phi_next) dense_next_[j] = 1.0;
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<double>& theta = theta_[i];
      std::vector<double>& e = trace_[i];
      const double rho_t = rho.empty() ? 1.0 : rho[i], lambda = lambda_[i];
      followon_[i] = rho_previous_[i] * gamma_t_[i] * followon_[i] + interest_;
      const double emphasis = lambda * interest_ + (1.0 - lambda) * followon_[i];
      for (std::size_t j = 0; j < n_; ++j) e[j] = rho_t * (gamma_t_[i] * lambda * e[j] + emphasis * dense_[j]);
      double v = 0.0, v_next = 0.0;
      for (std::size_t j = 0; j < n_; ++j) {
        v += dense_[j] * theta[j];
        v_next += dense_next_[j] * theta[j];
      }
      const double delta = r[i] + gamma_next[i] * v_next - v;
      for (std::size_t j = 0; j < n_; ++j) theta[j] += alpha_ * delta * e[j];
      double v_after = 0.0;
      for (std::size_t j = 0; j < n_; ++j) v_after += dense_next_[j] * theta[j];
      td_errors_[i] = delta;
      predictions_[i] = v_after;
      gamma_t_[i] = gamma_next[i];
      rho_previous_[i] = rho_t;
    }
  }

  const std::vector<double>& weights(std::size_t i) const { return theta_[i]; }
  const std::vector<double>& trace(std::size_t i) const { return trace_[i]; }
  const std::vector<double>& predictions() const { return predictions_; }
  const std::vector<double>& td_errors() const { return td_errors_; }

 private:
  std::size_t n_;
  double alpha_, interest_;
  std::vector<double> lambda_, dense_, dense_next_;
  std::vector<std::vector<double>> theta_, trace_;
  std::vector<double> gamma_t_, rho_previous_, followon_, predictions_, td_errors_;
};

}  // namespace nexting::testing
