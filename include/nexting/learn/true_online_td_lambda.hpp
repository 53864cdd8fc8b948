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
// at φ_t by an amount that needs v_t before the pass that writes φ_t. When φ_t is the previous step's
// φ_{t+1}, as in a stream, v_t is that step's prediction φ_{t+1}ᵀθ_{t+1}, carried; otherwise a read pass
// over φ_t computes it first. Either way a step writes θ only at φ_t, as TD(λ) does.

#include "nexting/learn/td_lambda.hpp"

namespace nexting {

/// True-online TD(λ) with dutch traces; the same hyperparameters as td_lambda.
struct true_online_td_lambda : td_lambda {
  static constexpr bool changes_kernel = true;
  static constexpr entering_policy park_entering = entering_policy::when_most_stay;
  static constexpr trace_kind trace = trace_kind::dutch;

  /// Carried (internal order): v_old and the last prediction with the features it was made at; and scratch.
  template <class Scalar>
  struct state {
    using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    vector v_old, v_carried, correction, kappa;
    detail::carried_features carried;
    bool continues = false;  // this step's φ_t is the last step's φ_{t+1}
    void resize(std::size_t p, std::size_t n, std::size_t) {
      for (vector* v : {&v_old, &v_carried, &correction, &kappa}) v->setZero(static_cast<Eigen::Index>(p));
      carried.active.reserve(n);
    }
    void reset() {
      v_old.setZero();
      v_carried.setZero();
      carried.active.clear();
    }
    template <class Core>
    void save(io::byte_writer& out, const Core&) const {
      for (const vector* v : {&v_old, &v_carried}) out.put_array(v->data(), static_cast<std::size_t>(v->size()));
      carried.save(out);
    }
    template <class Core>
    void restore(io::byte_reader& in, Core& core) {
      for (vector* v : {&v_old, &v_carried})
        in.get_array(v->data(), static_cast<std::size_t>(v->size()), "true-online TD's carried values");
      carried.restore(in, core.n);
    }
    bool all_finite() const { return v_old.allFinite(); }
    bool all_finite(std::size_t k) const { return std::isfinite(v_old[static_cast<Eigen::Index>(k)]); }
  };

  true_online_td_lambda() = default;
  explicit true_online_td_lambda(double step_size) { alpha = step_size; }

  void validate() const {
    validate_as("true_online_td_lambda");
    detail::require(!alpha_bound, "true_online_td_lambda: the alpha-bound is for the accumulating and replacing "
                    "traces (the dutch trace has alpha inside it)");
  }
  void write_configuration(io::byte_writer& out, const bank_options& bank) const {
    out.put_string("true_online_td_lambda");
    td_lambda::write_configuration(out, bank);
  }

  template <class Scalar>
  static void prepare(detail::bank_core<Scalar>&, state<Scalar>& s, const sparse_features& phi, const sparse_features&) {
    s.continues = s.carried.continues(phi);
  }
  template <class Scalar>
  static void finish(detail::bank_core<Scalar>&, state<Scalar>& s, const sparse_features&, const sparse_features& phi_next) {
    s.carried.remember(phi_next);
  }

  template <class Scalar>
  static void step_range(detail::bank_core<Scalar>& core, state<Scalar>& s, const sparse_features& phi,
                         const sparse_features& phi_next, std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    if (count <= 0) return;
    if (core.active.enabled) return step_range_following(core, s, lo, hi);
    std::size_t next_fold = 0;
    if (!s.continues) core.sum_at_phi(false, phi, next_fold, lo, hi, s.v_carried);
    set_correction(core, s, lo, hi);
    core.set_keep(lo, hi);
    auto keep = core.keep.segment(first, count), correction = s.correction.segment(first, count),
         v = core.v.segment(first, count), v_next = core.v_next.segment(first, count);
    v.setZero();
    v_next.setZero();
    // One pass: θ stays the same while z grows (θ̃ −= α Δz D), summing θ_tᵀφ_t and θ_tᵀφ_{t+1}; then
    // θ −= α ρ (v_t − v_old) at φ_t.
    std::size_t shared = 0;
    for (feature_index j : phi) {
      core.fold_column(j, next_fold, lo, hi);
      auto column = core.theta.col(j).segment(first, count);
      column -= keep;
      v += column;
      if (phi_next.contains(j)) {
        v_next += column;
        ++shared;
      }
      column -= correction;
    }
    read_rest_of_next(core, phi, phi_next, next_fold, lo, hi);
    update_from_sums(core, s, shared, lo, hi);
  }

 private:
  /// The correction α ρ (v_t − v_old), known before the pass.
  template <class Scalar>
  static void set_correction(detail::bank_core<Scalar>& core, state<Scalar>& s, std::size_t lo, std::size_t hi) {
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      if (group.eager)  // e_t = ρ_t φ_t: α κ e_t − α ρ (v_t − v_old) φ_t is α ρ δ φ_t
        s.correction.segment(a, m).setZero();
      else
        s.correction.segment(a, m) = static_cast<Scalar>(group.alpha * group.rho) * (s.v_carried - s.v_old).segment(a, m);
    }
  }

  /// The change-following step (active_columns.hpp): the correction is the same P-vector at every feature
  /// of φ_t, so C takes it with the keep. The pass then sums φ_tᵀθ̃ and φ_{t+1}ᵀθ̃ after the correction,
  /// which the sums add back (|φ_t| times, and at the |φ_t ∩ φ_{t+1}| shared features).
  template <class Scalar>
  static void step_range_following(detail::bank_core<Scalar>& core, state<Scalar>& s, std::size_t lo, std::size_t hi) {
    const active_columns& plan = core.active;
    core.begin_following_step(lo, hi);
    if (!s.continues) core.sum_at_phi_following(false, lo, hi, s.v_carried);
    set_correction(core, s, lo, hi);
    core.set_keep(lo, hi);
    update_eager_groups(core, lo, hi);  // with γ = 0, e_t = ρ_t φ_t, and the correction cancels: θ += α ρ δ φ_t
    auto keep = core.slots(core.keep, lo, hi);
    const auto correction = core.slots(s.correction, lo, hi);
    keep += correction;
    following_pass(core, lo, hi, !s.continues, [&](const column_visit&, std::size_t) { return common_keep(core); });
    const std::size_t phi_count = plan.parked_visits.size() + plan.staying + plan.direct_visits.size();
    core.slots(core.v, lo, hi) += static_cast<Scalar>(phi_count) * correction;
    core.slots(core.v_next, lo, hi) += static_cast<Scalar>(plan.shared) * correction;
    update_from_sums(core, s, plan.shared, lo, hi);
  }

  /// From the stored sums before the correction, in core.v and core.v_next: δ, θ's trace term, and the
  /// values carried to the next step.
  template <class Scalar>
  static void update_from_sums(detail::bank_core<Scalar>& core, state<Scalar>& s, std::size_t shared, std::size_t lo,
                               std::size_t hi) {
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto d = core.d.segment(a, m), delta = core.delta.segment(a, m), gv = core.v.segment(a, m),
           gv_next = core.v_next.segment(a, m), v_old = s.v_old.segment(a, m), c = s.correction.segment(a, m);
      if (group.eager) {  // δ was known before the pass, and v_next is after the update (td_lambda's)
        gv = core.r.segment(a, m) - delta;
        s.kappa.segment(a, m) = delta;
        v_old = gv_next;
        s.v_carried.segment(a, m) = gv_next;
        continue;
      }
      gv += group.z_phi * d;
      gv_next += group.z_next * d;
      delta = core.r.segment(a, m) + static_cast<Scalar>(group.gamma_next) * gv_next - gv;
      auto kappa = s.kappa.segment(a, m);
      kappa = delta + gv - v_old;  // what multiplies α e_t
      d += static_cast<Scalar>(group.scale) * kappa;
      v_old = gv_next;  // θ_tᵀφ_{t+1}, the next step's v_old
      // φ_{t+1}ᵀθ_{t+1}: the trace's term, and the correction at the features φ_{t+1} shares with φ_t.
      gv_next += (static_cast<Scalar>(group.scale) * group.z_next) * kappa - static_cast<Scalar>(shared) * c;
      s.v_carried.segment(a, m) = gv_next;  // the next step's v_t, if its φ_t is this φ_{t+1}
    }
  }
};

}  // namespace nexting
