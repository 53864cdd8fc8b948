#pragma once
// Linear TD(λ) with replacing traces (Singh & Sutton 1996): with binary features, an active feature's
// trace is set to 1 instead of incremented,
//
//   e_t(j) = ρ_t                 if φ_t(j) = 1
//   e_t(j) = ρ_t γ_t λ e_{t−1}(j)  otherwise
//   δ_t    = r_{t+1} + γ_{t+1} φ_{t+1}ᵀθ_t − φ_tᵀθ_t,    θ_{t+1} = θ_t + α δ_t e_t
//
// (ρ ≡ 1 on-policy). A trace never exceeds ρ, so a feature that stays active does not pile up eligibility.
// In the lazy scheme (bank_core.hpp) z(j) is set to ρ/B_t at the active features, so each one changes by
// its own Δz(j) and θ̃ keeps θ with its own α Δz(j) D per feature and group.

#include "nexting/learn/td_lambda.hpp"

namespace nexting {

/// TD(λ) with replacing traces; the same hyperparameters as td_lambda.
struct replacing_td_lambda : td_lambda {
  static constexpr bool changes_kernel = true;
  static constexpr entering_policy park_entering = entering_policy::never;
  static constexpr trace_kind trace = trace_kind::replacing;

  replacing_td_lambda() = default;
  explicit replacing_td_lambda(double step_size) { alpha = step_size; }

  void validate() const { validate_as("replacing_td_lambda"); }
  void write_configuration(io::byte_writer& out, const bank_options& bank) const {
    out.put_string("replacing_td_lambda");
    td_lambda::write_configuration(out, bank);
  }

  template <class Scalar, class State>
  static void step_range(detail::bank_core<Scalar>& core, State&, const sparse_features& phi, const sparse_features& phi_next,
                         std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    if (count <= 0) return;
    if (core.active.enabled) return step_range_following(core, lo, hi);
    auto v = core.v.segment(first, count), v_next = core.v_next.segment(first, count);
    v.setZero();
    v_next.setZero();
    std::size_t next_fold = 0, k = 0;
    for (feature_index j : phi) {
      core.fold_column(j, next_fold, lo, hi);
      keep_own(core, j, k++, lo, hi);
      const auto column = core.theta.col(j).segment(first, count);
      v += column;
      if (phi_next.contains(j)) v_next += column;
    }
    read_rest_of_next(core, phi, phi_next, next_fold, lo, hi);
    update_from_sums(core, lo, hi);
  }

 private:
  /// The change-following step (active_columns.hpp). A parked feature was in φ_{t−1}, so its z(j) is the
  /// group's Z and its Δz(j) the same for all of them: C takes it. The other features of φ_t keep their own
  /// Δz(j) (so an entering feature is never parked at once).
  template <class Scalar>
  static void step_range_following(detail::bank_core<Scalar>& core, std::size_t lo, std::size_t hi) {
    core.begin_following_step(lo, hi);
    core.set_keep(lo, hi);
    update_eager_groups(core, lo, hi);  // with γ = 0, e_t = ρ_t φ_t here too
    following_pass(core, lo, hi, false,
                   [&](const column_visit& visit, std::size_t g) { return own_keep(core, visit.position, g); });
    update_from_sums(core, lo, hi);
  }

  /// θ stays the same while z(j) changes by its own Δz(j): θ̃(j) −= α Δz(j) D in each group, for the
  /// feature at `position` in φ_t (in an eager group, θ̃(j) −= keep: its update, update_eager_groups).
  template <class Scalar>
  static void keep_own(detail::bank_core<Scalar>& core, feature_index j, std::size_t position, std::size_t lo,
                       std::size_t hi) {
    for (std::size_t g = 0; g < core.groups.size(); ++g) {
      const auto [a, m] = core.overlap(core.groups[g], lo, hi);
      const auto own = own_keep(core, position, g);
      if (m && own.coefficient != Scalar(0))
        core.theta.col(j).segment(a, m) -= own.coefficient * Eigen::Map<const typename detail::bank_core<Scalar>::vector>(own.source + a, m);
    }
  }
  /// That change in group g, as a bank_core::own_change: α Δz(j) times D, or 1 times the eager group's keep.
  template <class Scalar>
  static typename detail::bank_core<Scalar>::own_change own_keep(const detail::bank_core<Scalar>& core, std::size_t position,
                                                         std::size_t g) {
    const auto& group = core.groups[g];
    if (group.eager) return {Scalar(1), core.keep.data()};
    const double change = group.changes[position];
    return {change != 0.0 ? static_cast<Scalar>(group.alpha * change) : Scalar(0), core.d.data()};
  }
};

}  // namespace nexting
