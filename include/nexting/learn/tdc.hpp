#pragma once
// TDC, linear TD with gradient correction (Sutton, Maei, Precup, Bhatnagar, Silver, Szepesvári & Wiewiora
// 2009), off-policy as in Maei (2011):
//
//   δ_t     = r_{t+1} + γ_{t+1} θ_tᵀφ_{t+1} − θ_tᵀφ_t
//   θ_{t+1} = θ_t + α ρ_t (δ_t φ_t − γ_{t+1} (φ_tᵀw_t) φ_{t+1})
//   w_{t+1} = w_t + β (ρ_t δ_t − φ_tᵀw_t) φ_t
//
// It is GTD(λ) with λ = 0 (then e_t = ρ_t φ_t), so it takes GTD(λ)'s kernel and refuses trace groups
// with λ ≠ 0.

#include <vector>

#include "nexting/learn/gtd_lambda.hpp"

namespace nexting {

/// TDC: the hyperparameters of gtd_lambda; every trace group must have λ = 0.
struct tdc : gtd_lambda {
  tdc() = default;
  tdc(double step_size, double secondary_step_size) : gtd_lambda(step_size, secondary_step_size) {}

  void validate() const { validate_as("tdc"); }
  void write_configuration(io::byte_writer& out, const bank_options& bank) const {
    out.put_string("tdc");
    gtd_lambda::write_configuration(out, bank);
  }
  void check_groups(const std::vector<trace_group>& groups) const {
    for (std::size_t g = 0; g < groups.size(); ++g)
      detail::require(groups[g].lambda == 0.0, "tdc: trace group ", g, " has lambda ", groups[g].lambda,
                      "; TDC is GTD(lambda) with lambda = 0 (use gtd_lambda for other lambdas)");
  }
};

}  // namespace nexting
