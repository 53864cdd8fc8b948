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
// Cost: one pass over φ_t ∪ φ_{t+1} in θ and over φ_t in w, with a read of w at φ_{t+1} ∖ φ_t: w_tᵀφ_t is
// carried from the previous step as w_tᵀφ_{t+1} (read after that step's writes), so the changes of both
// vectors are known before the pass. When φ_t is not the previous step's φ_{t+1}, a read pass computes it.

#include "nexting/learn/td_lambda.hpp"

namespace nexting {

/// GTD(λ): td_lambda's hyperparameters (alpha is α, the step size of θ) and beta, that of w.
struct gtd_lambda : td_lambda {
  static constexpr bool changes_kernel = true;
  static constexpr entering_policy park_entering = entering_policy::always;
  static constexpr bool two_weight_vectors = true;

  /// β > 0, the step size of the second weight vector w. Smaller than α, typically by 10 to 100 times.
  double beta = 0.01;

  gtd_lambda() = default;
  gtd_lambda(double step_size, double secondary_step_size) {
    alpha = step_size;
    beta = secondary_step_size;
  }

  double secondary_step() const { return beta; }

  /// Carried from step to step (internal order): q = eᵀw, and u = wᵀφ and δ of the last step; u_next =
  /// w_{t+1}ᵀφ_{t+1} with the features it was read at. The rest is scratch.
  template <class Scalar>
  struct state {
    using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
    vector q, u_previous, delta_previous, u_next, u, keep_w, correction_theta, offset_less_correction;
    detail::carried_features carried;
    bool continues = false;  // this step's φ_t is the last step's φ_{t+1}
    void resize(std::size_t p, std::size_t n, std::size_t) {
      for (vector* v : {&q, &u_previous, &delta_previous, &u_next, &u, &keep_w, &correction_theta, &offset_less_correction})
        v->setZero(static_cast<Eigen::Index>(p));
      carried.active.reserve(n);
    }
    void reset() {
      for (vector* v : {&q, &u_previous, &delta_previous, &u_next}) v->setZero();
      carried.active.clear();
    }
    template <class Core>
    void save(io::byte_writer& out, const Core& core) const {
      for (const vector* v : {&q, &u_previous, &delta_previous, &u_next})
        out.put_array(v->data(), static_cast<std::size_t>(v->size()));
      carried.save(out);
      for (const auto& g : core.groups) {  // kept by recursion, so saved rather than recomputed
        out.put(g.z_squares);
        out.put(g.trace_dot_phi);
        out.put(g.trace_norm2);
      }
    }
    template <class Core>
    void restore(io::byte_reader& in, Core& core) {
      for (vector* v : {&q, &u_previous, &delta_previous, &u_next})
        in.get_array(v->data(), static_cast<std::size_t>(v->size()), "GTD's carried values");
      carried.restore(in, core.n);
      for (auto& g : core.groups) {
        g.z_squares = in.get<double>("a trace's sum of squares");
        g.trace_dot_phi = in.get<double>("a trace's e'phi");
        g.trace_norm2 = in.get<double>("a trace's squared norm");
        detail::require(std::isfinite(g.z_squares) && g.z_squares >= 0.0 && std::isfinite(g.trace_dot_phi) &&
                            std::isfinite(g.trace_norm2) && g.trace_norm2 >= 0.0,
                        "learner_bank state: a trace's sums are out of range");
      }
    }
    bool all_finite() const { return q.allFinite() && u_next.allFinite(); }
    bool all_finite(std::size_t k) const {
      return std::isfinite(q[static_cast<Eigen::Index>(k)]) && std::isfinite(u_next[static_cast<Eigen::Index>(k)]);
    }
  };

  void validate() const { validate_as("gtd_lambda"); }
  void write_configuration(io::byte_writer& out, const bank_options& bank) const {
    out.put_string("gtd_lambda");
    td_lambda::write_configuration(out, bank);
    out.put(beta);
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
    if (core.active.enabled) return step_range_following(core, s, phi_next, lo, hi);
    std::size_t next_fold = 0;
    auto u = s.u.segment(first, count);
    if (s.continues)
      u = s.u_next.segment(first, count);
    else
      core.sum_at_phi(true, phi, next_fold, lo, hi, s.u);
    set_changes(core, s, lo, hi);
    auto keep = core.keep.segment(first, count), keep_w = s.keep_w.segment(first, count),
         correction = s.correction_theta.segment(first, count), v = core.v.segment(first, count),
         v_next = core.v_next.segment(first, count), u_next = s.u_next.segment(first, count);
    v.setZero();
    v_next.setZero();
    u_next.setZero();
    // One pass over φ_t ∪ φ_{t+1}: sum θ_tᵀφ_t and θ_tᵀφ_{t+1}, then write θ's and w's changes there, and
    // sum w_{t+1}ᵀφ_{t+1} for the next step.
    for (feature_index j : phi) {
      core.fold_column(j, next_fold, lo, hi);
      auto column = core.theta.col(j).segment(first, count);
      auto w = core.secondary.col(j).segment(first, count);
      column -= keep;
      v += column;
      w -= keep_w;
      if (phi_next.contains(j)) {
        v_next += column;
        column -= correction;
        u_next += w;
      }
    }
    for (feature_index j : phi_next) {
      if (phi.contains(j)) continue;
      core.fold_column(j, next_fold, lo, hi);
      auto column = core.theta.col(j).segment(first, count);
      v_next += column;
      column -= correction;
      u_next += core.secondary.col(j).segment(first, count);
    }
    for (const auto& f : core.background_folds) core.apply_fold(f, lo, hi);
    update_from_sums(core, s, phi_next.active_count(), lo, hi);
  }

 protected:
  /// Before the pass: q_t = ρ_t(γ_t λ (q_{t−1} + β δ_{t−1} ‖e_{t−1}‖² − β u_{t−1} e_{t−1}ᵀφ_{t−1}) + u_t), and
  /// from it θ's correction α γ_{t+1}(1 − λ) q_t at φ_{t+1}; θ's keep α Δz D, and w's keep β Δz D plus its
  /// correction β u_t, at φ_t.
  template <class Scalar>
  static void set_changes(detail::bank_core<Scalar>& core, state<Scalar>& s, std::size_t lo, std::size_t hi) {
    core.set_keep(lo, hi);
    const auto beta = static_cast<Scalar>(core.secondary_step);
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto q = s.q.segment(a, m), gu = s.u.segment(a, m);
      const auto decay = static_cast<Scalar>(group.rho * group.gamma_t * group.spec.lambda);
      q = static_cast<Scalar>(group.rho) * gu +
          decay * (q + (beta * static_cast<Scalar>(group.previous_trace_norm2)) * s.delta_previous.segment(a, m) -
                   (beta * static_cast<Scalar>(group.previous_trace_dot_phi)) * s.u_previous.segment(a, m));
      s.correction_theta.segment(a, m) = static_cast<Scalar>(group.alpha * group.gamma_next * (1.0 - group.spec.lambda)) * q;
      s.keep_w.segment(a, m) =
          static_cast<Scalar>(core.secondary_step * group.common_change) * core.d.segment(a, m) + beta * gu;
    }
  }

  /// The change-following step (active_columns.hpp). Every feature of φ_t takes θ's keep and w's, every
  /// feature of φ_{t+1} θ's correction, and A after the step is φ_{t+1}: C takes keep + correction and the
  /// second C w's keep. A parked feature that leaves gets its correction back; one of φ_t that was not
  /// parked takes its keeps, and the correction if it stays; one that enters takes the correction and is
  /// parked. The sums φ_tᵀθ̃ and φ_{t+1}ᵀθ̃ are those before the correction, w_{t+1}ᵀφ_{t+1} after the writes.
  template <class Scalar>
  static void step_range_following(detail::bank_core<Scalar>& core, state<Scalar>& s, const sparse_features& phi_next,
                                   std::size_t lo, std::size_t hi) {
    const active_columns& plan = core.active;
    core.begin_following_step(lo, hi);
    if (s.continues)
      core.slots(s.u, lo, hi) = core.slots(s.u_next, lo, hi);
    else
      core.sum_at_phi_following(true, lo, hi, s.u);
    set_changes(core, s, lo, hi);
    update_eager_groups(core, s, lo, hi);
    const auto keep = core.slots(core.keep, lo, hi), keep_w = core.slots(s.keep_w, lo, hi),
               correction = core.slots(s.correction_theta, lo, hi);
    auto v = core.slots(core.v, lo, hi), v_next = core.slots(core.v_next, lo, hi), u_next = core.slots(s.u_next, lo, hi);
    core.parked_offset(lo, hi) += (keep + correction).template cast<double>();
    core.parked_offset_w(lo, hi) += keep_w.template cast<double>();
    core.refresh_offset(lo, hi);
    const bool phi_folded = !s.continues;
    // φ_tᵀθ̃ of the parked features before the correction, from S and C before those that leave are
    // materialised (so that their visits need not sum them), with the folds that wait at them (those of the
    // leaving ones included, unless sum_at_phi_following has done them).
    core.sum_parked_pending(lo, hi, false, !phi_folded);
    const auto waiting = core.slots(std::as_const(core.pending_now), lo, hi);
    const std::size_t parked_phi = plan.staying + plan.parked_visits.size();
    v = core.parked_total(parked_phi, lo, hi) + static_cast<Scalar>(parked_phi) * correction +
        (phi_folded ? waiting : core.slots(std::as_const(core.pending_phi), lo, hi));
    // The parked features that leave get the correction back, each in one pass with one that enters and is
    // parked where there is one (pass_leaving_and_joining, in θ̃ and in w̃). The plan parks every entering
    // feature or none.
    const std::size_t pairs = plan.entering.empty() || !plan.entering.front().moves
                                  ? 0
                                  : std::min(plan.parked_visits.size(), plan.entering.size());
    if (pairs) core.slots(s.offset_less_correction, lo, hi) = core.scalar_offset(lo, hi) - correction;
    for (std::size_t k = 0; k < plan.parked_visits.size(); ++k) {
      const column_visit& visit = plan.parked_visits[k];
      if (k < pairs) {
        core.pass_leaving_and_joining(visit, !phi_folded, plan.entering[k], lo, hi, false, s.offset_less_correction.data());
        core.pass_leaving_and_joining(visit, !phi_folded, plan.entering[k], lo, hi, true);
      } else {
        core.template pass_column<true, 1, 0, false>(visit, lo, hi, false, !phi_folded, s.correction_theta.data(),
                                                     nullptr);
        core.template pass_column<true, 0, 0, false>(visit, lo, hi, true, !phi_folded, nullptr, nullptr);
      }
    }
    for (const column_visit& visit : plan.direct_visits) {
      if (!phi_folded) core.fold_visit(visit, lo, hi);
      auto column = core.column(visit.j, lo, hi);
      column -= keep;
      v += column;
      core.column_w(visit.j, lo, hi) -= keep_w;
      if (visit.moves) {
        column -= correction;
        core.park(visit.j, lo, hi);
      }
    }
    v_next.setZero();
    u_next.setZero();
    for (std::size_t k = pairs; k < plan.entering.size(); ++k) {
      const column_visit& visit = plan.entering[k];
      if (visit.moves) {
        core.template pass_column<false, 0, -1, true>(visit, lo, hi, false, true, nullptr, nullptr,
                                                      s.correction_theta.data());
        core.template pass_column<false, 0, 0, true>(visit, lo, hi, true, true, nullptr, nullptr);
      } else {
        core.template pass_column<false, 0, -1, false>(visit, lo, hi, false, true, nullptr, core.v_next.data(),
                                                       s.correction_theta.data());
        core.template pass_column<false, 0, 0, false>(visit, lo, hi, true, true, nullptr, s.u_next.data());
      }
    }
    const std::size_t parked_next = plan.next_members.size();
    v_next += core.parked_total(parked_next, lo, hi) + static_cast<Scalar>(parked_next) * correction + waiting;
    u_next += core.parked_total_w(parked_next, lo, hi) + core.parked_pending(lo, hi, true);
    for (const auto& f : core.background_folds) core.apply_fold(f, lo, hi);
    if (plan.rebase) core.rebase_parked(lo, hi);
    update_from_sums(core, s, phi_next.active_count(), lo, hi);
  }

  /// A γ = 0 group updated eagerly (td_lambda::update_eager_groups): e_t = ρ_t φ_t and θ's correction is 0,
  /// so θ += α ρ δ φ_t and w += β (ρ δ − wᵀφ_t) φ_t, both the same at every feature of φ_t: θ's keep is
  /// −α ρ δ and w's β wᵀφ_t − β ρ δ.
  template <class Scalar>
  static void update_eager_groups(detail::bank_core<Scalar>& core, state<Scalar>& s, std::size_t lo, std::size_t hi) {
    td_lambda::update_eager_groups(core, lo, hi);
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (group.eager && m)
        s.keep_w.segment(a, m) -= static_cast<Scalar>(core.secondary_step * group.rho) * core.delta.segment(a, m);
    }
  }

  /// From the sums in core.v, core.v_next (before θ's correction) and s.u_next (stored part, after the
  /// writes): δ, the trace's term, and the values carried to the next step.
  template <class Scalar>
  static void update_from_sums(detail::bank_core<Scalar>& core, state<Scalar>& s, std::size_t phi_next_count, std::size_t lo,
                               std::size_t hi) {
    const auto next_count = static_cast<Scalar>(phi_next_count);
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto d = core.d.segment(a, m), delta = core.delta.segment(a, m), gv = core.v.segment(a, m),
           gv_next = core.v_next.segment(a, m);
      if (group.eager) {  // δ was known before the pass, and v_next and u_next are after the update
        gv = core.r.segment(a, m) - delta;
        s.u_previous.segment(a, m) = s.u.segment(a, m);
        s.delta_previous.segment(a, m) = delta;
        continue;
      }
      gv += group.z_phi * d;
      gv_next += group.z_next * d;
      delta = core.r.segment(a, m) + static_cast<Scalar>(group.gamma_next) * gv_next - gv;
      d += static_cast<Scalar>(group.scale) * delta;
      gv_next += (static_cast<Scalar>(group.scale) * group.z_next) * delta - next_count * s.correction_theta.segment(a, m);
      // w_{t+1}ᵀφ_{t+1}: the stored part was summed after this step's writes; the lazy part is β Σz D_{t+1}.
      s.u_next.segment(a, m) += static_cast<Scalar>(core.secondary_step * group.sum_next) * d;
      s.u_previous.segment(a, m) = s.u.segment(a, m);
      s.delta_previous.segment(a, m) = delta;
    }
  }

  void validate_as(const char* name) const {
    td_lambda::validate_as(name);
    detail::require(!alpha_bound, name, ": the alpha-bound needs one D per weight vector; it is for td_lambda and "
                    "replacing_td_lambda");
    detail::require(std::isfinite(beta) && beta > 0.0, name, ": beta must be finite and > 0, got ", beta);
  }

};

}  // namespace nexting
