#pragma once
// The P-wide passes of a step that TD(λ) and the learners built on it share, on the lazy state of
// bank_core.hpp (θ = θ̃ + α z D, and the trace's update D += δ B): the change-following pass over the
// parked columns (active_columns.hpp), the eager update of γ = 0 groups, the read of φ_{t+1}'s other
// columns, and equation 3's δ from the sums. Private to the learners (nexting::detail).

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <utility>

#include "nexting/features/sparse_features.hpp"
#include "nexting/learn/active_columns.hpp"
#include "nexting/learn/bank_core.hpp"

namespace nexting::detail {

/// The learners' shared passes; td_lambda and every learner derived from it inherit them.
struct td_kernel {
 protected:
  /// The same step, visiting only the columns that change (the plan of active_columns, made by
  /// bank_core::schedule_folds). Parked columns hold θ̃ + C: their keep is C += α Δz D.
  template <class Scalar>
  static void step_range_following(bank_core<Scalar>& core, std::size_t lo, std::size_t hi) {
    core.begin_following_step(lo, hi);
    core.set_keep(lo, hi);
    update_eager_groups(core, lo, hi);
    following_pass(core, lo, hi, false, [&](const column_visit&, std::size_t) { return common_keep(core); });
    update_from_sums(core, lo, hi);
  }

  /// The keep of every feature of φ_t, core.keep, as a column's change in a direct visit.
  template <class Scalar>
  static typename bank_core<Scalar>::own_change common_keep(const bank_core<Scalar>& core) {
    return {Scalar(1), core.keep.data()};
  }

  /// The P-wide pass of a change-following step over [lo, hi), after begin_following_step, with core.keep
  /// what every feature of φ_t that was parked loses: C += keep. direct_keep(visit, g) gives the change
  /// in group g of a column of φ_t that was not, a bank_core::own_change (the same keep, but for the
  /// replacing trace). It sums the stored φ_tᵀθ̃ after the keep into core.v, and φ_{t+1}ᵀθ̃ into
  /// core.v_next; phi_folded says that sum_at_phi_following has already done the folds of φ_t's visits.
  template <class Scalar, class DirectKeep>
  static void following_pass(bank_core<Scalar>& core, std::size_t lo, std::size_t hi, bool phi_folded,
                             DirectKeep&& direct_keep) {
    const active_columns& plan = core.active;
    auto v = core.slots(core.v, lo, hi), v_next = core.slots(core.v_next, lo, hi);
    core.add_keep_to_offset(lo, hi);
    // φ_tᵀθ̃ of the parked features, from S and C before those that leave are materialised (so that their
    // visits need not sum them), with the folds that wait at them (those of the leaving ones included,
    // unless sum_at_phi_following has done them).
    core.sum_parked_pending(lo, hi, false, !phi_folded);
    const auto waiting = core.slots(std::as_const(core.pending_now), lo, hi);
    v = core.parked_total(plan.staying + plan.parked_visits.size(), lo, hi) +
        (phi_folded ? waiting : core.slots(std::as_const(core.pending_phi), lo, hi));
    // The parked features that leave, each with one that enters and is parked where there is one (in one
    // pass: pass_leaving_and_joining). The plan parks either every entering feature or none.
    const std::size_t pairs = plan.entering.empty() || !plan.entering.front().moves
                                  ? 0
                                  : std::min(plan.parked_visits.size(), plan.entering.size());
    for (std::size_t k = 0; k < plan.parked_visits.size(); ++k) {
      if (k < pairs)
        core.pass_leaving_and_joining(plan.parked_visits[k], !phi_folded, plan.entering[k], lo, hi);
      else
        core.template pass_column<true, 0, 0, false>(plan.parked_visits[k], lo, hi, false, !phi_folded, nullptr,
                                                     nullptr);
    }
    // φ_t's other features take their keep directly, as in the full pass; those that stay are parked.
    for (const column_visit& visit : plan.direct_visits)
      core.pass_direct(visit, lo, hi, !phi_folded, [&](std::size_t g) { return direct_keep(visit, g); }, core.v.data());
    // φ_{t+1}ᵀθ̃: the parked features come from S and C; the features that enter and were not parked with
    // a leaving one above are read (or parked).
    // (The plan parks either every entering feature or none: only those not parked are read into v_next.)
    const bool read_entering = pairs < plan.entering.size() && !plan.entering[pairs].moves;
    if (read_entering) v_next.setZero();
    for (std::size_t k = pairs; k < plan.entering.size(); ++k) {
      const column_visit& visit = plan.entering[k];
      if (visit.moves)
        core.template pass_column<false, 0, 0, true>(visit, lo, hi, false, true, nullptr, nullptr);
      else
        core.template pass_column<false, 0, 0, false>(visit, lo, hi, false, true, nullptr, core.v_next.data());
    }
    if (read_entering)
      v_next += core.parked_total(plan.next_members.size(), lo, hi) + waiting;
    else
      v_next = core.parked_total(plan.next_members.size(), lo, hi) + waiting;
    for (const auto& f : core.background_folds) core.apply_fold(f, lo, hi);
    if (plan.rebase) core.rebase_parked(lo, hi);
  }

  /// A trace group with constant γ = 0 (an eager group) has e_t = ρ_t φ_t and δ_t = r_{t+1} − φ_tᵀθ_t: δ needs
  /// no column of φ_{t+1}, so it is known before the columns are visited, from S and C (no fold waits at
  /// an eager group's columns) and the columns of φ_t that are not parked. Its update θ += α ρ δ φ_t is then
  /// the keep of every column of φ_t, −α ρ δ: C takes it for the parked ones, and the visits of those
  /// that leave, materialised with the new C, take it with their write. So the group needs no lazy trace,
  /// no epoch and no fold, and φ_{t+1}ᵀθ_{t+1} comes out of the pass as it is.
  template <class Scalar>
  static void update_eager_groups(bank_core<Scalar>& core, std::size_t lo, std::size_t hi) {
    const active_columns& plan = core.active;
    const auto parked = static_cast<double>(plan.staying + plan.parked_visits.size());
    for (const auto& group : core.groups) {
      if (!group.eager) continue;
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto delta = core.delta.segment(a, m);
      delta = core.r.segment(a, m) -
              (plan.sum.segment(a, m) - parked * plan.offset.segment(a, m)).template cast<Scalar>();
      for (const column_visit& visit : plan.direct_visits) delta -= core.theta.col(visit.j).segment(a, m);
      core.keep.segment(a, m) = static_cast<Scalar>(-group.alpha * group.rho) * delta;
    }
  }

  /// Sums φ_{t+1}ᵀθ̃ over the features of φ_{t+1} not in φ_t (folding them first), then does the
  /// background folds.
  template <class Scalar>
  static void read_rest_of_next(bank_core<Scalar>& core, const sparse_features& phi, const sparse_features& phi_next,
                                std::size_t& next_fold, std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    auto v_next = core.v_next.segment(first, count);
    for (feature_index j : phi_next) {
      if (phi.contains(j)) continue;
      core.fold_column(j, next_fold, lo, hi);
      v_next += core.theta.col(j).segment(first, count);
    }
    for (const auto& f : core.background_folds) core.apply_fold(f, lo, hi);
  }

  /// From the stored sums in core.v and core.v_next: equation 3's δ = r + γ_{t+1} φ_{t+1}ᵀθ − φ_tᵀθ, then
  /// θ += αδe, which is D += δ B, and v_{t+1} after the update.
  template <class Scalar>
  static void update_from_sums(bank_core<Scalar>& core, std::size_t lo, std::size_t hi) {
    for (const auto& group : core.groups) {
      const auto [a, m] = core.overlap(group, lo, hi);
      if (m == 0) continue;
      auto d = core.d.segment(a, m), delta = core.delta.segment(a, m), gv = core.v.segment(a, m),
           gv_next = core.v_next.segment(a, m);
      if (group.eager) {  // δ was known before the pass (update_eager_groups), and v_next is after the update
        gv = core.r.segment(a, m) - delta;
        continue;
      }
      // In one loop over the slice, each GVF in this order: the lazy parts of v and v_next, δ (equation 3),
      // D += B δ, and v_{t+1} after the update, φ_{t+1}ᵀθ_{t+1} = φ_{t+1}ᵀθ_t + α δ B Σ_{j∈φ_{t+1}} z(j).
      const Scalar z_phi = group.z_phi, z_next = group.z_next, gamma = static_cast<Scalar>(group.gamma_next),
                   scale = static_cast<Scalar>(group.scale), after = scale * z_next;
      const Scalar* r = core.r.data() + a;
      Scalar *dp = d.data(), *deltap = delta.data(), *vp = gv.data(), *vnp = gv_next.data();
      for (Eigen::Index i = 0; i < m; ++i) {
        const Scalar di = dp[i], vi = vp[i] + z_phi * di, vni = vnp[i] + z_next * di;
        const Scalar error = r[i] + gamma * vni - vi;
        vp[i] = vi;
        deltap[i] = error;
        dp[i] = di + scale * error;
        vnp[i] = vni + after * error;
      }
    }
  }
};

}  // namespace nexting::detail
