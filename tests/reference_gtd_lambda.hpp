#pragma once
// The textbook GTD(λ) (Maei 2011; the Horde paper, Sutton et al. 2011), per GVF, dense: eᵀw is the full
// dot product over all n features.
//
//   δ_t     = r_{t+1} + γ_{t+1} θ_tᵀφ_{t+1} − θ_tᵀφ_t
//   e_t     = ρ_t (φ_t + γ_t λ e_{t−1})
//   θ_{t+1} = θ_t + α (δ_t e_t − γ_{t+1} (1 − λ) (e_tᵀw_t) φ_{t+1})
//   w_{t+1} = w_t + β (δ_t e_t − (w_tᵀφ_t) φ_t)

#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"
#include "reference_dense.hpp"

namespace nexting::testing {

class reference_gtd_lambda {
 public:
  reference_gtd_lambda(std::size_t n, std::vector<double> lambdas, double alpha, double beta)
      : n_(n), alpha_(alpha), beta_(beta), lambda_(std::move(lambdas)), theta_(lambda_.size(), std::vector<double>(n, 0.0)),
        w_(theta_), trace_(theta_), gamma_t_(lambda_.size(), 0.0), predictions_(lambda_.size(), 0.0),
        td_errors_(lambda_.size(), 0.0), e_dot_w_(lambda_.size(), 0.0) {}

  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next, const std::vector<double>& rho) {
    dense(phi, x_);
    dense(phi_next, x_next_);
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<double>&theta = theta_[i], &w = w_[i], &e = trace_[i];
      const double lambda = lambda_[i];
      const double delta = r[i] + gamma_next[i] * dot(theta, x_next_) - dot(theta, x_);
      for (std::size_t j = 0; j < n_; ++j) e[j] = rho[i] * (x_[j] + gamma_t_[i] * lambda * e[j]);
      double e_dot_w = 0.0;
      for (std::size_t j = 0; j < n_; ++j) e_dot_w += e[j] * w[j];
      const double w_phi = dot(w, x_);
      for (std::size_t j = 0; j < n_; ++j) {
        theta[j] += alpha_ * (delta * e[j] - gamma_next[i] * (1.0 - lambda) * e_dot_w * x_next_[j]);
        w[j] += beta_ * (delta * e[j] - w_phi * x_[j]);
      }
      td_errors_[i] = delta;
      predictions_[i] = dot(theta, x_next_);
      e_dot_w_[i] = e_dot_w;
      gamma_t_[i] = gamma_next[i];
    }
  }

  const std::vector<double>& weights(std::size_t i) const { return theta_[i]; }
  const std::vector<double>& secondary_weights(std::size_t i) const { return w_[i]; }
  const std::vector<double>& predictions() const { return predictions_; }
  const std::vector<double>& td_errors() const { return td_errors_; }
  /// e_tᵀw_t of the last step, the dense product.
  const std::vector<double>& e_dot_w() const { return e_dot_w_; }

 private:
  std::size_t n_;
  std::vector<double> x_, x_next_;  // φ_t and φ_{t+1}, dense
  double alpha_, beta_;
  std::vector<double> lambda_;
  std::vector<std::vector<double>> theta_, w_, trace_;
  std::vector<double> gamma_t_, predictions_, td_errors_, e_dot_w_;
};

}  // namespace nexting::testing
