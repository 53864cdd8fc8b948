#pragma once
// GTD(λ) (Maei 2011; the form of the Horde paper, Sutton et al. 2011), a gradient-TD learner that stays
// stable off-policy, with ρ_t = π(a_t|s_t)/μ(a_t|s_t):
//
//   δ_t     = r_{t+1} + γ_{t+1} θ_tᵀφ_{t+1} − θ_tᵀφ_t
//   e_t     = ρ_t (φ_t + γ_t λ e_{t−1})
//   θ_{t+1} = θ_t + α (δ_t e_t − γ_{t+1} (1 − λ) (e_tᵀw_t) φ_{t+1})
//   w_{t+1} = w_t + β (δ_t e_t − (w_tᵀφ_t) φ_t)
//
// Both weight vectors take the trace's term lazily from one D (bank_core.hpp): θ = θ̃ + α z D and
// w = w̃ + β z D, with D += δ B. The rest changes θ at φ_{t+1} and w at φ_t only.
//
// eᵀw in O(1) per GVF. The product e_tᵀw_t over the trace's whole support would cost support × P. Instead
// each GVF carries q_t = e_tᵀw_t from step to step. With u_t = w_tᵀφ_t (read at φ_t anyway),
//   e_{t−1}ᵀw_t = e_{t−1}ᵀ(w_{t−1} + β(δ_{t−1} e_{t−1} − u_{t−1} φ_{t−1}))
//               = q_{t−1} + β δ_{t−1} ‖e_{t−1}‖² − β u_{t−1} e_{t−1}ᵀφ_{t−1}
//   q_t         = ρ_t (γ_t λ e_{t−1}ᵀw_t + u_t)
// where ‖e‖² and eᵀφ are scalars of the trace group. A cut (ρ_t γ_t λ = 0) restarts it at q_t = ρ_t u_t.
// docs/architecture.md derives it; the tests hold it to the dense product.
//
// Cost: the pass over φ_t ∪ φ_{t+1} reads both matrices; the second writes θ at φ_{t+1} and w at φ_t, in
// blocks of slots that stay in cache between the two.

#include <algorithm>

#include "nexting/learn/td_lambda.hpp"

namespace nexting {

/// GTD(λ): td_lambda's hyperparameters (alpha is α, the step size of θ) and beta, that of w.
struct gtd_lambda : td_lambda {
  static constexpr bool two_weight_vectors = true;

  /// β > 0, the step size of the second weight vector w. Smaller than α, typically by 10 to 100 times.
  double beta = 0.01;

  gtd_lambda() = default;
  gtd_lambda(double step_size, double secondary_step_size) {
    alpha = step_size;
    beta = secondary_step_size;
  }

  double secondary_step() const { return beta; }

  /// Carried from step to step (internal order): q = eᵀw, u = wᵀφ_t and δ of the last step; and scratch.
  template <class Scalar>
  struct state {
    using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    vector q, u_previous, delta_previous, keep_w, u, correction_theta, correction_w;
    void resize(std::size_t p) {
      for (vector* v : {&q, &u_previous, &delta_previous, &keep_w, &u, &correction_theta, &correction_w})
        v->setZero(static_cast<Eigen::Index>(p));
    }
    void reset() {
      q.setZero();
      u_previous.setZero();
      delta_previous.setZero();
    }
    template <class Core>
    void save(io::byte_writer& out, const Core& core) const {
      for (const vector* v : {&q, &u_previous, &delta_previous}) out.put_array(v->data(), static_cast<std::size_t>(v->size()));
      for (const auto& g : core.groups) {  // kept by recursion, so saved rather than recomputed
        out.put(g.z_squares);
        out.put(g.trace_dot_phi);
        out.put(g.trace_norm2);
      }
    }
    template <class Core>
    void restore(io::byte_reader& in, Core& core) {
      for (vector* v : {&q, &u_previous, &delta_previous})
        in.get_array(v->data(), static_cast<std::size_t>(v->size()), "GTD's carried values");
      for (auto& g : core.groups) {
        g.z_squares = in.get<double>("a trace's sum of squares");
        g.trace_dot_phi = in.get<double>("a trace's e'phi");
        g.trace_norm2 = in.get<double>("a trace's squared norm");
        detail::require(std::isfinite(g.z_squares) && g.z_squares >= 0.0 && std::isfinite(g.trace_dot_phi) &&
                            std::isfinite(g.trace_norm2) && g.trace_norm2 >= 0.0,
                        "learner_bank state: a trace's sums are out of range");
      }
    }
    bool all_finite() const { return q.allFinite(); }
    bool all_finite(std::size_t k) const { return std::isfinite(q[static_cast<Eigen::Index>(k)]); }
  };

  void validate() const { validate_as("gtd_lambda"); }
  void write_configuration(io::byte_writer& out) const {
    out.put_string("gtd_lambda");
    td_lambda::write_configuration(out);
    out.put(beta);
  }

  /// Slots per block: one block's columns of φ_t ∪ φ_{t+1}, in both matrices, stay in cache between passes.
  template <class Scalar>
  static constexpr std::size_t block = 512 / sizeof(Scalar);

  template <class Scalar>
  static void step_range(bank_core<Scalar>& core, state<Scalar>& s, const sparse_features& phi,
                         const sparse_features& phi_next, std::size_t lo, std::size_t hi) {
    for (std::size_t b = lo; b < hi; b += block<Scalar>) step_block(core, s, phi, phi_next, b, std::min(hi, b + block<Scalar>));
  }

 protected:
  void validate_as(const char* name) const {
    td_lambda::validate_as(name);
    detail::require(std::isfinite(beta) && beta > 0.0, name, ": beta must be finite and > 0, got ", beta);
  }

 private:
  template <class Scalar>
  static void step_block(bank_core<Scalar>& core, state<Scalar>& s, const sparse_features& phi,
                         const sparse_features& phi_next, std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    core.set_keep(lo, hi);
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m) s.keep_w.segment(a, m) = static_cast<Scalar>(core.secondary_step * group.coefficient / group.scale) * core.d.segment(a, m);
    }
    auto keep = core.keep.segment(first, count), keep_w = s.keep_w.segment(first, count),
         v = core.v.segment(first, count), v_next = core.v_next.segment(first, count), u = s.u.segment(first, count);
    v.setZero();
    v_next.setZero();
    u.setZero();
    // Pass 1: both weights stay the same while z grows; sum θ_tᵀφ_t, θ_tᵀφ_{t+1} and w_tᵀφ_t.
    std::size_t next_fold = 0;
    for (feature_index j : phi) {
      core.fold_column(j, next_fold, lo, hi);
      auto column = core.theta.col(j).segment(first, count);
      column -= keep;
      v += column;
      if (phi_next.contains(j)) v_next += column;
      auto w = core.secondary.col(j).segment(first, count);
      w -= keep_w;
      u += w;
    }
    read_rest_of_next(core, phi, phi_next, next_fold, lo, hi);

    const auto next_count = static_cast<Scalar>(phi_next.active_count());
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto d = core.d.segment(a, m), delta = core.delta.segment(a, m), gv = core.v.segment(a, m),
           gv_next = core.v_next.segment(a, m), gu = s.u.segment(a, m), q = s.q.segment(a, m),
           u_previous = s.u_previous.segment(a, m), delta_previous = s.delta_previous.segment(a, m);
      const auto beta = static_cast<Scalar>(core.secondary_step);
      gv += group.z_phi * d;
      gv_next += group.z_next * d;
      gu += static_cast<Scalar>(core.secondary_step * group.sum_phi) * d;
      delta = core.r.segment(a, m) + static_cast<Scalar>(group.gamma_next) * gv_next - gv;
      // q_t = ρ_t(γ_t λ (q_{t−1} + β δ_{t−1} ‖e_{t−1}‖² − β u_{t−1} e_{t−1}ᵀφ_{t−1}) + u_t)
      const auto decay = static_cast<Scalar>(group.rho * group.gamma_t * group.spec.lambda);
      q = static_cast<Scalar>(group.rho) * gu +
          decay * (q + (beta * static_cast<Scalar>(group.previous_trace_norm2)) * delta_previous -
                   (beta * static_cast<Scalar>(group.previous_trace_dot_phi)) * u_previous);
      auto correction_theta = s.correction_theta.segment(a, m), correction_w = s.correction_w.segment(a, m);
      correction_theta = static_cast<Scalar>(group.alpha * group.gamma_next * (1.0 - group.spec.lambda)) * q;
      correction_w = beta * gu;
      d += static_cast<Scalar>(group.scale) * delta;
      gv_next += (static_cast<Scalar>(group.scale) * group.z_next) * delta - next_count * correction_theta;
      u_previous = gu;
      delta_previous = delta;
    }
    // Pass 2: θ −= α γ′(1 − λ)(eᵀw) at φ_{t+1}, and w −= β (wᵀφ_t) at φ_t.
    const auto correction_theta = s.correction_theta.segment(first, count), correction_w = s.correction_w.segment(first, count);
    for (feature_index j : phi_next) core.theta.col(j).segment(first, count) -= correction_theta;
    for (feature_index j : phi) core.secondary.col(j).segment(first, count) -= correction_w;
  }
};

}  // namespace nexting
