#pragma once
// True-online TD(λ) (van Seijen & Sutton 2014; van Seijen, Mahmood, Pilarski, Machado & Sutton, JMLR
// 2016), whose online updates equal the online λ-return algorithm's exactly. With the dutch trace and a
// state-dependent γ, in the off-policy form of van Hasselt, Mahmood & Sutton (2014) written with the trace
// free of α (ρ ≡ 1 gives the on-policy equations of the papers):
//
//   δ_t     = r_{t+1} + γ_{t+1} θ_tᵀφ_{t+1} − θ_tᵀφ_t
//   e_t     = ρ_t (γ_t λ e_{t−1} + (1 − α ρ_t γ_t λ e_{t−1}ᵀφ_t) φ_t)
//   θ_{t+1} = θ_t + α (δ_t + v_t − v_old) e_t − α ρ_t (v_t − v_old) φ_t
//
// with v_t = θ_tᵀφ_t and v_old = θ_{t−1}ᵀφ_t (the previous step's θᵀφ_{t+1} before its update; 0 at the
// start). The dutch trace depends on α, φ, γ, λ and ρ but not on the cumulant, so a group still shares it.
//
// In the lazy scheme (bank_core.hpp) the trace's term is D += (δ + v − v_old) B. The last term changes θ
// at φ_t by an amount that needs v_t, which the pass over φ_t computes, so the kernel makes that pass in
// blocks of slots small enough that the second write of the same columns finds them in cache.

#include <algorithm>

#include "nexting/learn/td_lambda.hpp"

namespace nexting {

/// True-online TD(λ) with dutch traces; the same hyperparameters as td_lambda.
struct true_online_td_lambda : td_lambda {
  static constexpr trace_kind trace = trace_kind::dutch;

  /// v_old of every GVF (internal order), and the step's ρ(v − v_old) (scratch).
  template <class Scalar>
  struct state {
    using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    vector v_old, correction;
    void resize(std::size_t p) {
      v_old.setZero(static_cast<Eigen::Index>(p));
      correction.setZero(static_cast<Eigen::Index>(p));
    }
    void reset() { v_old.setZero(); }
    template <class Core>
    void save(io::byte_writer& out, const Core&) const {
      out.put_array(v_old.data(), static_cast<std::size_t>(v_old.size()));
    }
    template <class Core>
    void restore(io::byte_reader& in, Core&) {
      in.get_array(v_old.data(), static_cast<std::size_t>(v_old.size()), "true-online TD's v_old");
    }
    bool all_finite() const { return v_old.allFinite(); }
    bool all_finite(std::size_t k) const { return std::isfinite(v_old[static_cast<Eigen::Index>(k)]); }
  };

  true_online_td_lambda() = default;
  explicit true_online_td_lambda(double step_size) { alpha = step_size; }

  void validate() const { validate_as("true_online_td_lambda"); }
  void write_configuration(io::byte_writer& out) const {
    out.put_string("true_online_td_lambda");
    td_lambda::write_configuration(out);
  }

  /// Slots per block: one block's columns of φ_t stay in cache between the two passes.
  template <class Scalar>
  static constexpr std::size_t block = 512 / sizeof(Scalar);

  template <class Scalar>
  static void step_range(bank_core<Scalar>& core, state<Scalar>& s, const sparse_features& phi,
                         const sparse_features& phi_next, std::size_t lo, std::size_t hi) {
    for (std::size_t b = lo; b < hi; b += block<Scalar>) step_block(core, s, phi, phi_next, b, std::min(hi, b + block<Scalar>));
  }

 private:
  template <class Scalar>
  static void step_block(bank_core<Scalar>& core, state<Scalar>& s, const sparse_features& phi,
                         const sparse_features& phi_next, std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    core.set_keep(lo, hi);
    auto keep = core.keep.segment(first, count), v = core.v.segment(first, count),
         v_next = core.v_next.segment(first, count);
    v.setZero();
    v_next.setZero();
    // Pass 1: θ stays the same while z grows (θ̃ −= α Δz D at φ_t), summing θ_tᵀφ_t and θ_tᵀφ_{t+1}.
    std::size_t next_fold = 0, shared = 0;
    for (feature_index j : phi) {
      core.fold_column(j, next_fold, lo, hi);
      auto column = core.theta.col(j).segment(first, count);
      column -= keep;
      v += column;
      if (phi_next.contains(j)) {
        v_next += column;
        ++shared;
      }
    }
    read_rest_of_next(core, phi, phi_next, next_fold, lo, hi);

    auto correction = s.correction.segment(first, count);
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto d = core.d.segment(a, m), delta = core.delta.segment(a, m), gv = core.v.segment(a, m),
           gv_next = core.v_next.segment(a, m), v_old = s.v_old.segment(a, m), c = s.correction.segment(a, m);
      gv += group.z_phi * d;
      gv_next += group.z_next * d;
      delta = core.r.segment(a, m) + static_cast<Scalar>(group.gamma_next) * gv_next - gv;
      const auto kappa = (delta + gv - v_old).eval();  // what multiplies α e_t
      c = static_cast<Scalar>(group.alpha * group.rho) * (gv - v_old);
      v_old = gv_next;  // θ_tᵀφ_{t+1}, the next step's v_old
      d += static_cast<Scalar>(group.scale) * kappa;
      // φ_{t+1}ᵀθ_{t+1}: the trace's term, and the correction at the features φ_{t+1} shares with φ_t.
      gv_next += (static_cast<Scalar>(group.scale) * group.z_next) * kappa - static_cast<Scalar>(shared) * c;
    }
    // Pass 2: θ −= α ρ (v − v_old) at φ_t.
    for (feature_index j : phi) core.theta.col(j).segment(first, count) -= correction;
  }
};

}  // namespace nexting
