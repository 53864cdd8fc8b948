#pragma once
// The textbook TDC (Sutton et al. 2009; off-policy as in Maei 2011), per GVF, dense, with no trace:
//
//   δ_t     = r_{t+1} + γ_{t+1} θ_tᵀφ_{t+1} − θ_tᵀφ_t
//   θ_{t+1} = θ_t + α ρ_t (δ_t φ_t − γ_{t+1} (φ_tᵀw_t) φ_{t+1})
//   w_{t+1} = w_t + β (ρ_t δ_t − φ_tᵀw_t) φ_t

#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"
#include "reference_dense.hpp"

namespace nexting::testing {

class reference_tdc {
 public:
  reference_tdc(std::size_t n, std::size_t p, double alpha, double beta)
      : n_(n), alpha_(alpha), beta_(beta), theta_(p, std::vector<double>(n, 0.0)), w_(theta_), predictions_(p, 0.0),
        td_errors_(p, 0.0) {}

  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next, const std::vector<double>& rho) {
    dense(phi, x_);
    dense(phi_next, x_next_);
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<double>&theta = theta_[i], &w = w_[i];
      const double delta = r[i] + gamma_next[i] * dot(theta, x_next_) - dot(theta, x_);
      const double w_phi = dot(w, x_);
      for (std::size_t j = 0; j < n_; ++j) {
        const double x = x_[j], x_next = x_next_[j];
        theta[j] += alpha_ * rho[i] * (delta * x - gamma_next[i] * w_phi * x_next);
        w[j] += beta_ * (rho[i] * delta - w_phi) * x;
      }
      td_errors_[i] = delta;
      predictions_[i] = dot(theta, x_next_);
    }
  }

  const std::vector<double>& weights(std::size_t i) const { return theta_[i]; }
  const std::vector<double>& secondary_weights(std::size_t i) const { return w_[i]; }
  const std::vector<double>& predictions() const { return predictions_; }
  const std::vector<double>& td_errors() const { return td_errors_; }

 private:
  std::size_t n_;
  std::vector<double> x_, x_next_;  // φ_t and φ_{t+1}, dense
  double alpha_, beta_;
  std::vector<std::vector<double>> theta_, w_;
  std::vector<double> predictions_, td_errors_;
};

}  // namespace nexting::testing
