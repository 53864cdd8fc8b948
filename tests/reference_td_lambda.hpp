#pragma once
// The textbook implementation the learner bank is held to: for every GVF its own dense weight vector
// θ^i ∈ R^n and dense eligibility trace e^i ∈ R^n, updated literally by the paper's equations 3 and 4
// with section 6's state-dependent γ:
//
//   e^i_t     = γ^i_t λ^i e^i_{t−1} + φ_t
//   δ^i_t     = r^i_{t+1} + γ^i_{t+1} φ_{t+1}ᵀθ^i_t − φ_tᵀθ^i_t
//   θ^i_{t+1} = θ^i_t + α δ^i_t e^i_t
//
// O(n × P) per step, in double precision, with no sharing and no cleverness. Tests only.

#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"

namespace nexting::testing {

class reference_td_lambda {
 public:
  reference_td_lambda(std::size_t n, std::vector<double> lambdas, double alpha)
      : n_(n), alpha_(alpha), lambda_(std::move(lambdas)) {
    const std::size_t p = lambda_.size();
    theta_.assign(p, std::vector<double>(n, 0.0));
    trace_.assign(p, std::vector<double>(n, 0.0));
    gamma_t_.assign(p, 0.0);
    predictions_.assign(p, 0.0);
    td_errors_.assign(p, 0.0);
  }

  /// r and gamma_next hold r^i_{t+1} and γ^i_{t+1} for every GVF i.
  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next) {
    std::vector<double> dense(n_, 0.0), dense_next(n_, 0.0);
    for (auto j : phi) dense[j] = 1.0;
    for (auto j : phi_next) dense_next[j] = 1.0;
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<double>& theta = theta_[i];
      std::vector<double>& e = trace_[i];
      for (std::size_t j = 0; j < n_; ++j) e[j] = gamma_t_[i] * lambda_[i] * e[j] + dense[j];
      double v = 0.0, v_next = 0.0;
      for (std::size_t j = 0; j < n_; ++j) {
        v += dense[j] * theta[j];
        v_next += dense_next[j] * theta[j];
      }
      const double delta = r[i] + gamma_next[i] * v_next - v;
      for (std::size_t j = 0; j < n_; ++j) theta[j] += alpha_ * delta * e[j];
      double v_after = 0.0;
      for (std::size_t j = 0; j < n_; ++j) v_after += dense_next[j] * theta[j];
      td_errors_[i] = delta;
      predictions_[i] = v_after;
      gamma_t_[i] = gamma_next[i];
    }
  }

  const std::vector<double>& weights(std::size_t i) const { return theta_[i]; }
  const std::vector<double>& predictions() const { return predictions_; }
  const std::vector<double>& td_errors() const { return td_errors_; }

 private:
  std::size_t n_;
  double alpha_;
  std::vector<double> lambda_;
  std::vector<std::vector<double>> theta_, trace_;
  std::vector<double> gamma_t_, predictions_, td_errors_;
};

}  // namespace nexting::testing
