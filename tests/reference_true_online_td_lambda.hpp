#pragma once
// The textbook true-online TD(λ) (van Seijen & Sutton 2014; van Seijen et al., JMLR 2016), per GVF,
// dense, in the off-policy form of van Hasselt, Mahmood & Sutton (2014), which has the step size inside
// the trace; ρ ≡ 1 is the on-policy algorithm:
//
//   δ_t     = r_{t+1} + γ_{t+1} θ_tᵀφ_{t+1} − θ_tᵀφ_t
//   e_t     = ρ_t (γ_t λ e_{t−1} + α (1 − ρ_t γ_t λ φ_tᵀe_{t−1}) φ_t)
//   θ_{t+1} = θ_t + δ_t e_t + (e_t − α ρ_t φ_t)(θ_tᵀφ_t − θ_{t−1}ᵀφ_t)
//
// θ_{t−1}ᵀφ_t is kept as V_old: the previous step's θᵀφ_{t+1} before its update, 0 at the start.

#include <cstddef>
#include <vector>

#include "nexting/features/sparse_features.hpp"
#include "reference_dense.hpp"

namespace nexting::testing {

class reference_true_online_td_lambda {
 public:
  reference_true_online_td_lambda(std::size_t n, std::vector<double> lambdas, double alpha)
      : n_(n), alpha_(alpha), lambda_(std::move(lambdas)), theta_(lambda_.size(), std::vector<double>(n, 0.0)),
        trace_(theta_), gamma_t_(lambda_.size(), 0.0), v_old_(lambda_.size(), 0.0), predictions_(lambda_.size(), 0.0),
        td_errors_(lambda_.size(), 0.0) {}

  void step(const sparse_features& phi, const sparse_features& phi_next, const std::vector<double>& r,
            const std::vector<double>& gamma_next, const std::vector<double>& rho) {
    dense(phi, x_);
    dense(phi_next, x_next_);
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      std::vector<double>& theta = theta_[i];
      std::vector<double>& e = trace_[i];
      const double v = dot(theta, x_), v_next = dot(theta, x_next_);
      const double delta = r[i] + gamma_next[i] * v_next - v;
      const double decay = gamma_t_[i] * lambda_[i];
      const double e_phi = dot(e, x_);
      for (std::size_t j = 0; j < n_; ++j)
        e[j] = rho[i] * (decay * e[j] + alpha_ * (1.0 - rho[i] * decay * e_phi) * x_[j]);
      for (std::size_t j = 0; j < n_; ++j)
        theta[j] += delta * e[j] + (e[j] - alpha_ * rho[i] * x_[j]) * (v - v_old_[i]);
      v_old_[i] = v_next;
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
  double alpha_;
  std::vector<double> lambda_;
  std::vector<std::vector<double>> theta_, trace_;
  std::vector<double> gamma_t_, v_old_, predictions_, td_errors_;
};

}  // namespace nexting::testing
