#pragma once
// The structure-of-arrays state that every learner of a learner_bank works on, and the lazy traces
// that keep a step at O(active features × P).
//
// Layout. The weights are a P×n column-major matrix: column j holds the weights of feature j for all P
// GVFs side by side, so each active feature is one contiguous, vectorisable row operation. A learner
// with two weight vectors per GVF (the gradient-TD learners' θ and w) has a second matrix of the same
// shape. The GVFs are stored grouped by trace (internal slots), so a trace group owns a contiguous slice
// of every column.
//
// Lazy traces. A trace is nonzero on every feature seen in the recent past, so updating θ += αδe
// literally touches far more than the active features. Instead each trace group g keeps
//   e_t = B_t z_t,           B_t = Π_{k ≤ t} ρ_k γ_k λ  (a scalar),
// and each GVF i of the group keeps D^i_t = Σ_{s ≤ t} κ^i_s B_s, where κ is what multiplies the trace
// in the learner's update (δ for TD(λ)). The true weights are then
//   θ^i(j) = θ̃^i(j) + α z(j) D^i   (and w^i(j) = w̃^i(j) + β z(j) D^i for a second matrix),
// with θ̃ what is stored. The trace's update of every feature becomes D^i += κ^i B_t (O(1) per GVF),
// and keeping θ unchanged while z(j) changes by Δz(j) at the active features costs θ̃^i(j) −= α Δz(j) D^i
// there. When B_t would drop below renormalise_below (or ρ_t γ_t λ = 0, which cuts the trace), or rise
// above 1 (off-policy, ρ > 1), the group starts a new epoch: z is rescaled by B_t, B = 1 and D = 0, and the old epoch's (z, D) become "pending",
// to be folded into θ̃ as θ̃(j) += α z_old(j) D_old. A feature of φ_t or φ_{t+1} is folded in the same pass
// that reads it. The others may wait up to fold_epochs epochs (a fold_window): a feature that stays out of
// φ only has its z scaled at each epoch, so its window sums every later epoch's D with that scale and
// folds it once, while most features come back, and are folded by the visit that writes them anyway,
// before the window must close. The folds of the oldest window are spread over its last epoch, so no
// step pays for the whole trace at once. This is exact in exact arithmetic; the tests hold
// every learner to a textbook dense implementation.
//
// Change-following. A learner whose step supports it (td_lambda's follow_changes) also keeps the parked
// columns of active_columns.hpp, so that a step touches only the columns of the features that change.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "nexting/core/threads.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/active_columns.hpp"
#include "nexting/learn/trace_group.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace nexting {

/// How a trace takes in the active features φ_t, after decaying by ρ_t γ_t λ.
enum class trace_kind {
  accumulating,  ///< e = ρ(γλe + Mφ), with M = 1 but in emphatic TD(λ)
  replacing,     ///< e(j) = ρ at the active features, ρ γλ e(j) elsewhere
  dutch,         ///< e = ρ(γλe + (1 − α ρ γλ eᵀφ) φ), true-online TD(λ)'s trace
};

// The engine's state is private to the learner bank and its learners: nothing outside nexting/learn/ names it.
namespace detail {

/// A learner with no state beyond the bank's own.
struct no_learner_state {
  void resize(std::size_t, std::size_t, std::size_t) {}
  void reset() {}
  template <class Core>
  void save(io::byte_writer&, const Core&) const {}
  template <class Core>
  void restore(io::byte_reader&, Core&) {}
  bool all_finite() const { return true; }
  bool all_finite(std::size_t) const { return true; }
};

/// The φ_{t+1} of the previous step, for the learners that carry a value of φ_{t+1} to the next step,
/// where it holds only if that step's φ_t is the same features.
struct carried_features {
  std::vector<feature_index> active;
  bool continues(const sparse_features& phi) const {
    return active.size() == phi.active_count() && std::equal(active.begin(), active.end(), phi.begin());
  }
  void remember(const sparse_features& phi_next) { active.assign(phi_next.begin(), phi_next.end()); }
  void save(io::byte_writer& out) const { out.put_vector(active); }
  void restore(io::byte_reader& in, std::size_t n) {
    active = in.get_vector<feature_index>(n, "the carried features");
    active.reserve(n);  // so that a step never grows it
  }
};

template <class Scalar>
struct bank_core {
  using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  /// Ended epochs whose lazy part waits to be folded into θ̃ (and w̃). A feature j pending here still holds
  /// α pending_z(j) h in θ (β pending_z(j) h in w), where h sums the D of every epoch that ended since the
  /// window began, each times g_e, the scale of z since then: while j stays out of φ, z(j) = pending_z(j) g.
  struct fold_window {
    vector h;       // size: the group's
    double g = 1.0;
    std::vector<feature_index> members;  // the j that may still be pending here
    std::size_t cursor = 0;              // members[0, cursor) are done
    // Σ pending_z over the parked members: a parked column that stays is not visited, so its own fold
    // waits (for its leaving, or the window's close) and the sums over A take it from here in O(P);
    // parked_pending_now is its value for the current step's sums, parked_pending_phi its value before the
    // folds of the parked features that leave (for the sum over φ_t, taken from S before they leave).
    double parked_pending = 0.0, parked_pending_now = 0.0, parked_pending_phi = 0.0;
  };

  struct group_state {
    trace_group spec;
    // A constant γ = 0 under a change-following step that updates such a group eagerly
    // (td_lambda::update_eager_groups): e_t = ρ_t φ_t, kept as it is (B = 1), with no epochs and D = 0.
    bool eager = false;
    std::size_t begin = 0, size = 0;  // the group's internal slots
    double alpha = 0.0;               // the step size of the group's first weight vector
    double scale = 1.0;               // B_t
    double gamma_t = 0.0;             // γ_t: the γ_{t+1} of the previous step
    double gamma_next = 0.0;          // γ_{t+1} of the current step
    double rho = 1.0;                 // ρ_t of the current step
    double emphasis = 1.0;            // M_t, the weight of φ_t in an accumulating trace (emphatic TD; else 1)
    std::vector<double> z;            // the scaled trace, e = B z (dense, n)
    std::vector<std::uint8_t> listed;    // whether j is in `support`
    std::vector<feature_index> support;  // a superset of the j with z(j) ≠ 0
    double z_squares = 0.0;              // Σ z(j)², so that ‖e‖² = B² z_squares
    double common = 0.0;       // Z: z of a feature active on every step since the last cut (parked columns)
    double common_change = 0.0;  // this step's Δz at a feature of φ_t that was also in φ_{t−1}: what C takes
    double common_fold = 0.0;  // the Z of an epoch started this step, whose α Z D_old goes to C, or 0
    // The ended epochs still being folded: θ(j) also holds α pending_z(j) h of j's window.
    std::vector<fold_window> windows;    // a ring of fold_epochs slots, `live` of them from `oldest` on
    std::size_t oldest = 0, live = 0;
    std::vector<double> pending_z;          // where not yet folded, else 0 (dense, n)
    std::vector<std::uint8_t> window_of;    // the slot of j's window, where pending_z(j) ≠ 0 (dense, n)

    // Of the current step, after the trace took in φ_t:
    double coefficient = 0.0;           // what e_t adds at each feature of φ_t (ρ for accumulating traces)
    double increment = 0.0;             // Δz = coefficient / B_t there (accumulating and dutch traces)
    std::vector<double> changes;        // Δz at each feature of φ_t, in its order (replacing traces)
    double sum_phi = 0.0, sum_next = 0.0;  // Σ z over φ_t and over φ_{t+1}
    Scalar z_phi = 0, z_next = 0;          // α Σ z over φ_t and φ_{t+1}
    double trace_dot_phi = 0.0;            // e_tᵀφ_t
    double trace_norm2 = 0.0;              // ‖e_t‖²
    // Of the previous step (for learners that carry eᵀw from step to step):
    double previous_trace_dot_phi = 0.0, previous_trace_norm2 = 0.0;
  };

  /// θ̃(j) += coefficient × h over group g's slice (and the second matrix's own coefficient), h that of
  /// the window: the fold of one feature's ended epochs.
  struct fold {
    feature_index j;
    std::uint32_t group;
    std::uint32_t window;
    Scalar coefficient, secondary_coefficient;
    bool parked;  // j's column is parked (active_columns.hpp): S follows the fold
  };

  std::size_t n = 0;
  double renormalise_below = 0.0, trace_floor = 0.0;
  double secondary_step = 0.0;  // β, the step size of the second matrix (0: there is none)
  std::vector<group_state> groups;
  matrix theta, secondary;               // θ̃ and w̃, P×n (secondary is empty for one weight vector)
  vector d, keep, v, v_next, r, delta;   // internal order: D, α Δz D, φ_tᵀθ, φ_{t+1}ᵀθ, r, δ
  vector offset_now, offset_now_w;       // C (active_columns) in the scalar type, for the column writes
  vector pending_now, pending_phi;       // the parked columns' waiting folds (parked_pending, _at_phi)
  std::vector<fold> column_folds, background_folds, urgent;  // reused each step
  std::size_t full_pass_columns = 0;     // the columns the last full pass visited (φ_t ∪ φ_{t+1})
  active_columns active;                 // the parked columns of the change-following step
  std::size_t threads = 1;
  std::size_t block_slots = default_block_slots;  // see for_each_range
  /// 4096 slots: about 16 KiB of each float P-vector (32 KiB in double), so that the dozen a step uses
  /// fit a 512 KiB L2 cache.
  static constexpr std::size_t default_block_slots = 4096;

  bool has_secondary() const { return secondary.size() > 0; }
  std::size_t size() const { return static_cast<std::size_t>(d.size()); }

  auto segment(vector& x, const group_state& g) const {
    return x.segment(static_cast<Eigen::Index>(g.begin), static_cast<Eigen::Index>(g.size));
  }
  auto segment(const vector& x, const group_state& g) const {
    return x.segment(static_cast<Eigen::Index>(g.begin), static_cast<Eigen::Index>(g.size));
  }

  /// Σ_{j∈φ} z(j) of group g.
  static double sum_over(const group_state& g, const sparse_features& phi) {
    double sum = 0.0;
    for (feature_index j : phi) sum += g.z[j];
    return sum;
  }
  /// α Σ_{j∈φ} z(j): with D^i it gives the lazy part of φᵀθ^i.
  static Scalar z_sum(const group_state& g, const sparse_features& phi) {
    return static_cast<Scalar>(g.alpha * sum_over(g, phi));
  }

  void reset() {
    theta.setZero();
    secondary.setZero();
    d.setZero();
    for (group_state& g : groups) {
      for (feature_index j : g.support) {
        g.z[j] = 0.0;
        g.listed[j] = 0;
      }
      g.support.clear();
      for (fold_window& w : g.windows) {
        for (feature_index j : w.members) g.pending_z[j] = 0.0;
        w.members.clear();
        w.cursor = 0;
        w.g = 1.0;
        w.parked_pending = w.parked_pending_now = 0.0;
      }
      g.oldest = g.live = 0;
      g.scale = 1.0;
      g.gamma_t = 0.0;  // e_{−1} = 0, so γ_0 never matters
      g.z_squares = 0.0;
      g.trace_dot_phi = g.trace_norm2 = 0.0;
      g.common = g.common_fold = 0.0;
    }
    active.reset();
  }

  /// Runs work(lo, hi) over the internal slots [0, P), split into one contiguous range per thread, and each
  /// range into blocks of at most block_slots. A step's work is slot by slot, so a block can run all of it
  /// (every column it visits) before the next: its P-vectors (D, the keep, the sums, C and S) then stay in
  /// cache between columns instead of streaming from memory with each one, which matters once P × 4 bytes
  /// outgrows the L2 cache.
  template <class Work>
  void for_each_range(Work&& work) const {
    const std::size_t p = size();
    const auto in_blocks = [&](std::size_t lo, std::size_t hi) {
      for (std::size_t a = lo; a < hi; a += block_slots) work(a, std::min(hi, a + block_slots));
    };
#ifdef _OPENMP
    if (const std::size_t usable = detail::usable_threads(threads); usable > 1) {
#pragma omp parallel num_threads(static_cast<int>(usable))
      {
        const auto k = static_cast<std::size_t>(omp_get_thread_num());
        const auto count = static_cast<std::size_t>(omp_get_num_threads());
        // Boundaries on 64-byte lines, so that no two threads write the same cache line.
        constexpr std::size_t line = 64 / sizeof(Scalar);
        const auto bound = [&](std::size_t m) { return m == count ? p : std::min(p, p * m / count / line * line); };
        in_blocks(bound(k), bound(k + 1));
      }
      return;
    }
#endif
    in_blocks(0, p);
  }

  /// The part of group g's slice inside [lo, hi), as (first slot, count).
  static std::pair<Eigen::Index, Eigen::Index> overlap(const group_state& g, std::size_t lo, std::size_t hi) {
    const std::size_t a = std::max(lo, g.begin), b = std::min(hi, g.begin + g.size);
    return {static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b > a ? b - a : 0)};
  }

  /// (A parked column's fold also changes S, unless `follow_sum` is false: for a column just unparked.)
  void apply_fold(const fold& f, std::size_t lo, std::size_t hi, bool follow_sum = true) {
    const group_state& g = groups[f.group];
    const auto range = overlap(g, lo, hi);  // not a structured binding: the lambda below captures it (C++17)
    const Eigen::Index first = range.first, count = range.second;
    if (count == 0) return;
    const Scalar* pending = g.windows[f.window].h.data() + (first - static_cast<Eigen::Index>(g.begin));
    // One pass over the slice; where S follows, it loses the old weight and gains the new one.
    const auto add = [&](Scalar* column, double* sum, Scalar coefficient) {
      if (f.parked && follow_sum) {
        for (Eigen::Index i = 0; i < count; ++i) {
          const Scalar x = column[i] + coefficient * pending[i];
          sum[i] -= static_cast<double>(column[i]);
          sum[i] += static_cast<double>(x);
          column[i] = x;
        }
      } else {
        for (Eigen::Index i = 0; i < count; ++i) column[i] += coefficient * pending[i];
      }
    };
    add(theta.col(f.j).data() + first, active.sum.data() + first, f.coefficient);
    if (has_secondary()) add(secondary.col(f.j).data() + first, active.sum_w.data() + first, f.secondary_coefficient);
  }

  /// Applies, in order, the folds of column_folds from `next` on that belong to feature j.
  void fold_column(feature_index j, std::size_t& next, std::size_t lo, std::size_t hi) {
    while (next < column_folds.size() && column_folds[next].j == j) apply_fold(column_folds[next++], lo, hi);
  }

  /// Queues the fold of feature j's ended epochs in group g, marked done (and out of its window's parked
  /// sum). The fold is written where it is queued: one built on the stack and copied there would be read
  /// back whole just after its fields were stored one by one, which stalls the copy.
  void take_fold(feature_index j, std::size_t g, std::vector<fold>& into) {
    group_state& group = groups[g];
    double& pending = group.pending_z[j];
    const std::uint8_t slot = group.window_of[j];
    const bool parked = active.parked[j] != 0;
    if (parked) group.windows[slot].parked_pending -= pending;
    fold& f = into.emplace_back();
    f.j = j;
    f.group = static_cast<std::uint32_t>(g);
    f.window = slot;
    f.coefficient = static_cast<Scalar>(group.alpha * pending);
    f.secondary_coefficient = static_cast<Scalar>(secondary_step * pending);
    f.parked = parked;
    pending = 0.0;
  }

  /// Queues the fold of feature j's ended epochs in every group that has one, and marks it done.
  void take_folds(feature_index j, std::vector<fold>& into) {
    for (std::size_t g = 0; g < groups.size(); ++g)
      if (groups[g].pending_z[j] != 0.0) take_fold(j, g, into);
  }

  /// The slot of group g's window that began `age` windows after the oldest (live where age < live).
  static std::size_t slot(const group_state& group, std::size_t age) {
    return (group.oldest + age) % group.windows.size();
  }
  static fold_window& window(group_state& group, std::size_t age) { return group.windows[slot(group, age)]; }
  static const fold_window& window(const group_state& group, std::size_t age) {
    return group.windows[slot(group, age)];
  }

  /// Queues up to `budget` of the remaining folds of group g's oldest window; closes it when none remain.
  /// (A closed window's h stays as it is until a new epoch takes its slot, after the step.)
  void take_background_folds(std::size_t g, std::size_t budget, std::vector<fold>& into) {
    group_state& group = groups[g];
    if (group.live == 0) return;
    const std::size_t slot = group.oldest;
    fold_window& w = group.windows[slot];
    while (w.cursor < w.members.size() && budget > 0) {
      const feature_index j = w.members[w.cursor++];
      // already folded with an active feature, and perhaps pending again in a newer window
      if (group.pending_z[j] == 0.0 || group.window_of[j] != slot) continue;
      take_fold(j, g, into);
      --budget;
    }
    if (w.cursor == w.members.size()) {
      w.members.clear();
      w.cursor = 0;
      w.parked_pending = 0.0;  // exactly, whatever the rounding of its updates
      group.oldest = (group.oldest + 1) % group.windows.size();
      --group.live;
    }
  }

  /// Folds all of group g's oldest window into θ̃ now, and closes it.
  void finish_oldest_window(std::size_t g) {
    urgent.clear();
    take_background_folds(g, groups[g].windows[groups[g].oldest].members.size(), urgent);
    for_each_range([&](std::size_t lo, std::size_t hi) {
      for (const fold& f : urgent) apply_fold(f, lo, hi);
    });
  }

  /// Folds every window of group g into θ̃ now.
  void finish_pending(std::size_t g) {
    while (groups[g].live > 0) finish_oldest_window(g);
  }

  /// A group's fold windows, saved with the bank's state.
  void save_windows(io::byte_writer& out, const group_state& group) const {
    out.put<std::uint64_t>(group.windows.size());
    out.put<std::uint64_t>(group.oldest);
    out.put<std::uint64_t>(group.live);
    for (const fold_window& w : group.windows) {
      out.put_array(w.h.data(), static_cast<std::size_t>(w.h.size()));
      out.put(w.g);
      out.put_vector(w.members);
      out.put<std::uint64_t>(w.cursor);
      out.put(w.parked_pending);
    }
    out.put_vector(group.pending_z);
    out.put_vector(group.window_of);
  }
  /// Reads what save_windows wrote into the group's own buffers, checking that it is consistent.
  void restore_windows(io::byte_reader& in, group_state& group) const {
    const std::size_t k = group.windows.size();
    detail::require(in.get<std::uint64_t>("the fold windows") == k,
                    "learner_bank state: it has another number of fold windows (fold_epochs)");
    group.oldest = static_cast<std::size_t>(in.get<std::uint64_t>("the oldest fold window"));
    group.live = static_cast<std::size_t>(in.get<std::uint64_t>("the live fold windows"));
    detail::require(group.oldest < k && group.live <= k, "learner_bank state: the fold windows are out of range");
    for (fold_window& w : group.windows) {
      in.get_array(w.h.data(), static_cast<std::size_t>(w.h.size()), "a fold window's D");
      w.g = in.get<double>("a fold window's scale");
      w.members = in.get_vector<feature_index>(n, "a fold window's features");
      w.members.reserve(n);
      w.cursor = static_cast<std::size_t>(in.get<std::uint64_t>("a fold window's cursor"));
      w.parked_pending = in.get<double>("a fold window's parked sum");
      w.parked_pending_now = 0.0;
      detail::require(w.cursor <= w.members.size() && std::isfinite(w.g) && std::isfinite(w.parked_pending) &&
                          w.h.allFinite(),
                      "learner_bank state: a fold window is out of range or not finite");
      for (feature_index j : w.members) detail::require(j < n, "learner_bank state: a pending index is out of range");
    }
    in.get_array(group.pending_z.data(), n, "a pending trace");
    in.get_array(group.window_of.data(), n, "the pending features' windows");
    for (std::size_t j = 0; j < n; ++j)
      detail::require(std::isfinite(group.pending_z[j]) && (group.pending_z[j] == 0.0 || group.window_of[j] < k),
                      "learner_bank state: a pending feature's value or window is out of range");
  }

  /// Makes feature j pending in group g's window `slot` with pending_z(j) = value.
  static void join_window(group_state& group, std::size_t slot, feature_index j, double value) {
    group.pending_z[j] = value;
    group.window_of[j] = static_cast<std::uint8_t>(slot);
    group.windows[slot].members.push_back(j);
  }

  /// A new epoch for the group: the current (z, D) end, z is multiplied by `factor` (B_t of the old epoch),
  /// entries below the trace floor are dropped, and B = 1, D = 0. The ended D goes into every live window,
  /// and a new window takes the features that have z ≠ 0 and no pending fold. When all fold_epochs
  /// windows are live the oldest is folded first, all at once (schedule_folds makes that rare), before the
  /// ended epoch goes into the others.
  void start_epoch(std::size_t g, double factor) {
    group_state& group = groups[g];
    auto dg = segment(d, group);
    const bool ended = (dg.array() != Scalar(0)).any();
    std::size_t slot = 0;
    if (ended) {
      // A full ring's oldest window is folded first, without the ended epoch: its features then take that
      // epoch's z D in the new window, as every feature without a pending fold does.
      if (group.live == group.windows.size()) finish_oldest_window(g);
      for (std::size_t k = 0; k < group.live; ++k)  // (after a cut, g = 0: the window no longer changes)
        if (window(group, k).g != 0.0) window(group, k).h += static_cast<Scalar>(window(group, k).g) * dg;
      slot = (group.oldest + group.live) % group.windows.size();
      ++group.live;
      fold_window& w = group.windows[slot];
      w.h = dg;
      w.g = 1.0;
      w.members.clear();
      w.cursor = 0;
      w.parked_pending = w.parked_pending_now = 0.0;
      dg.setZero();
      // A parked column takes α Z D_old through C and only the rest, α (z(j) − Z) D_old, as its own fold
      // (one that already waits in a window keeps waiting there: its rest only scales with z).
      if (!active.empty()) {
        group.common_fold = group.common;
        for (feature_index j : active.members) {
          const double own = group.z[j] - group.common;
          if (own == 0.0 || group.pending_z[j] != 0.0) continue;
          join_window(group, slot, j, own);
          w.parked_pending += own;
        }
      }
    }
    for (std::size_t k = 0; k < group.live; ++k) window(group, k).g *= factor;
    // A cut (factor 0: every z becomes 0 and no window still scales) keeps no entry, without testing each.
    const bool cut = factor == 0.0;
    std::size_t kept = 0;
    double squares = 0.0;
    for (feature_index j : group.support) {
      // z(j) is e(j) at the ended epoch's start, where B was 1: a feature whose z is below the trace floor
      // changed each weight by at most α |δ| trace_floor a step over the epoch, so its fold is dropped
      // with it (it would otherwise join a window at every epoch, and be folded, until z underflows).
      if (ended && group.z[j] != 0.0 && !active.parked[j] && group.pending_z[j] == 0.0 &&
          std::abs(group.z[j]) > trace_floor)
        join_window(group, slot, j, group.z[j]);
      const double z = group.z[j] * factor;
      // A feature pending in a window that still scales keeps its z, which the window's h follows.
      if (!cut && (std::abs(z) > trace_floor ||
                   (group.pending_z[j] != 0.0 && group.windows[group.window_of[j]].g != 0.0))) {
        group.z[j] = z;
        group.support[kept++] = j;
        squares += z * z;
      } else {
        group.z[j] = 0.0;
        group.listed[j] = 0;
      }
    }
    group.support.resize(kept);
    group.z_squares = squares;
    group.scale = 1.0;
    group.common = std::abs(group.common * factor) > trace_floor ? group.common * factor : 0.0;  // as z(j) above
  }

  /// The trace's step for every group: decay by ρ_t γ_t λ (a new epoch where that gets small), then take in
  /// φ_t as `kind` says; afterwards the sums over φ_t and φ_{t+1} that the kernels need.
  void update_traces(trace_kind kind, const sparse_features& phi, const sparse_features& phi_next) {
    for (std::size_t g = 0; g < groups.size(); ++g) {
      group_state& group = groups[g];
      group.previous_trace_dot_phi = group.trace_dot_phi;
      group.previous_trace_norm2 = group.trace_norm2;
      group.common_fold = 0.0;
      if (group.eager) {
        set_cut_trace(group, phi);
        continue;
      }
      const double decay = group.gamma_t * group.spec.lambda * group.rho;  // e_{t−1} → ρ_t γ_t λ e_{t−1}
      // The step's coefficient of φ_t: ρ M of the accumulating trace, ρ of the replacing trace, and of the
      // dutch trace ρ(1 − α ρ γλ e_{t−1}ᵀφ_t).
      group.coefficient =
          kind == trace_kind::dutch       ? group.rho * (1.0 - group.alpha * decay * group.scale * sum_over(group, phi))
          : kind == trace_kind::replacing ? group.rho
                                          : group.rho * group.emphasis;
      const double scale = group.scale * group.gamma_t * group.spec.lambda * group.rho;
      // Off-policy, ρ > 1 can make B grow; B stays at most 1, so that D keeps its precision.
      if (scale < renormalise_below || scale > 1.0)
        start_epoch(g, scale);
      else
        group.scale = scale;
      group.increment = group.coefficient / group.scale;
      if (kind == trace_kind::replacing) {
        group.changes.clear();
        for (feature_index j : phi) {
          const double target = group.increment;  // e(j) = ρ
          group.changes.push_back(target - group.z[j]);
          add_to_trace(group, j, target - group.z[j]);
        }
        group.common_change = group.increment - group.common;  // z(j) = Z at a feature of φ_{t−1}
        group.common = group.increment;
      } else {
        if (group.increment != 0.0) group.sum_phi = add_to_trace(group, phi, group.increment);
        group.common += group.increment;
        group.common_change = group.increment;
      }
    }
    if (kind == trace_kind::replacing) {
      sums_over(phi, &group_state::sum_phi);
    } else {
      for (group_state& group : groups)  // the groups that added nothing at φ_t (the others summed it there)
        if (group.increment == 0.0) group.sum_phi = sum_over(group, phi);
    }
    sums_over(phi_next, &group_state::sum_next);
    for (group_state& group : groups) {
      group.z_phi = static_cast<Scalar>(group.alpha * group.sum_phi);
      group.z_next = static_cast<Scalar>(group.alpha * group.sum_next);
      group.trace_dot_phi = group.scale * group.sum_phi;
      group.trace_norm2 = group.scale * group.scale * group.z_squares;
    }
  }

  /// An eager group's trace, e_t = ρ_t φ_t (γ_t = 0 cuts e_{t−1}), stored as it is: z = e, B = 1. Its update
  /// needs no lazy part (td_lambda::step_range_following), so only trace() and the sums see z.
  static void set_cut_trace(group_state& group, const sparse_features& phi) {
    for (feature_index j : group.support) {
      group.z[j] = 0.0;
      group.listed[j] = 0;
    }
    group.support.clear();
    const double rho = group.rho;
    group.scale = 1.0;
    group.coefficient = group.increment = rho;
    group.common = group.common_change = 0.0;
    if (rho != 0.0)
      for (feature_index j : phi) {
        group.z[j] = rho;
        group.listed[j] = 1;
        group.support.push_back(j);
      }
    group.z_squares = rho * rho * static_cast<double>(group.support.size());
    group.sum_phi = rho * static_cast<double>(phi.active_count());
  }

  /// The α-bound (Dabney & Barto 2012): α_t = min(α_{t−1}, 1/|e_tᵀ(γ_{t+1}φ_{t+1} − φ_t)|) per group, after
  /// the trace took in φ_t. θ = θ̃ + α z D stays the same because D (and an unfinished epoch's D) grow by
  /// α_{t−1}/α_t: O(P) when α falls, which it does less and less often.
  void bound_step_sizes() {
    for (group_state& group : groups) {
      const double slope = std::abs(group.scale * (group.gamma_next * group.sum_next - group.sum_phi));
      if (!(slope * group.alpha > 1.0)) continue;
      const auto ratio = static_cast<Scalar>(group.alpha * slope);  // α_{t−1} / α_t
      group.alpha = 1.0 / slope;
      segment(d, group) *= ratio;
      for (std::size_t k = 0; k < group.live; ++k) window(group, k).h *= ratio;
      group.z_phi = static_cast<Scalar>(group.alpha * group.sum_phi);
      group.z_next = static_cast<Scalar>(group.alpha * group.sum_next);
    }
  }

  /// Puts feature j into the group's trace support, if it is not there yet.
  static void add_to_support(group_state& group, feature_index j) {
    if (!group.listed[j]) {
      group.listed[j] = 1;
      group.support.push_back(j);
    }
  }
  static void add_to_trace(group_state& group, feature_index j, double change) {
    if (change == 0.0) return;
    add_to_support(group, j);
    const double before = group.z[j];
    group.z[j] += change;
    group.z_squares += group.z[j] * group.z[j] - before * before;
  }
  /// The same change at every feature of φ (the accumulating and dutch traces), with Σz² summed in a
  /// local: through the member, each feature's update would wait for the previous one's store. Returns
  /// Σ_{j∈φ} z(j) afterwards, summed in φ's order as sum_over does.
  static double add_to_trace(group_state& group, const sparse_features& phi, double change) {
    double squares = group.z_squares, sum = 0.0;
    for (feature_index j : phi) {
      add_to_support(group, j);
      const double before = group.z[j];
      const double after = before + change;
      group.z[j] = after;
      squares += after * after - before * before;
      sum += after;
    }
    group.z_squares = squares;
    return sum;
  }

  /// Σ_{j∈φ} z(j) of every group into its member `sum`, up to four groups in one pass over φ: each group's
  /// sum is the same chain of additions in φ's order as sum_over's, but four chains run side by side.
  void sums_over(const sparse_features& phi, double group_state::*sum) {
    for (std::size_t g = 0; g < groups.size(); g += 4) {
      const std::size_t count = std::min<std::size_t>(4, groups.size() - g);
      const double* z[4];
      double total[4] = {0.0, 0.0, 0.0, 0.0};
      for (std::size_t k = 0; k < 4; ++k) z[k] = groups[g + std::min(k, count - 1)].z.data();
      for (feature_index j : phi)
        for (std::size_t k = 0; k < 4; ++k) total[k] += z[k][j];
      for (std::size_t k = 0; k < count; ++k) groups[g + k].*sum = total[k];
    }
  }

  /// Which old-epoch folds this step does: those of the features it reads anyway, in the order it reads
  /// them, and enough of the rest that each old epoch is done before its group's next epoch ends.
  /// With the change-following step, it also makes the step's plan of active_columns: which columns to
  /// visit and how, with the folds of each.
  void schedule_folds(const sparse_features& phi, const sparse_features& phi_next) {
    column_folds.clear();
    background_folds.clear();
    const std::size_t most_column_folds = (phi.active_count() + phi_next.active_count()) * groups.size();
    if (column_folds.capacity() < most_column_folds) column_folds.reserve(most_column_folds);  // once per size
    if (active.enabled) {
      plan_visits(phi, phi_next);
      // before the background folds, which may close a window
      snapshot_parked_pending(&fold_window::parked_pending_now);
    } else {
      for (feature_index j : phi) take_folds(j, column_folds);
      full_pass_columns = phi.active_count();
      for (feature_index j : phi_next)
        if (!phi.contains(j)) {
          take_folds(j, column_folds);
          ++full_pass_columns;
        }
    }
    // Only the oldest window of a full ring must close, at the next epoch: its folds are spread over the
    // steps left in this one. The others wait, and most of their features come back before then.
    for (std::size_t g = 0; g < groups.size(); ++g) {
      group_state& group = groups[g];
      if (group.live < group.windows.size()) continue;
      const fold_window& oldest = group.windows[group.oldest];
      const std::size_t remaining = oldest.members.size() - oldest.cursor;
      const double beta = group.gamma_next * group.spec.lambda;  // the next decay, if γ stays and ρ = 1
      const double steps_left =
          beta > 0.0 && beta < 1.0 ? std::floor(std::log(renormalise_below / group.scale) / std::log(beta)) : 0.0;
      const std::size_t budget =
          steps_left >= 1.0 ? static_cast<std::size_t>(std::ceil(remaining / std::min(steps_left, 1e9))) : remaining;
      take_background_folds(g, budget, background_folds);
    }
  }

  // ---- The change-following step (active_columns.hpp) ----

  /// Each window's parked_pending into `into` (0 for a window that is not live), for this step's sums.
  void snapshot_parked_pending(double fold_window::*into) {
    for (group_state& group : groups)
      for (std::size_t age = 0; age < group.windows.size(); ++age)
        window(group, age).*into = age < group.live ? window(group, age).parked_pending : 0.0;
  }

  /// The step's plan: the stale parked features, then φ_t's parked features that leave, φ_t's other
  /// features, and those of φ_{t+1} ∖ φ_t, each with its folds (taken in that order), and A after the
  /// step. A parked feature that stays is not visited: its fold waits (parked_pending).
  void plan_visits(const sparse_features& phi, const sparse_features& phi_next) {
    active_columns& a = active;
    a.stale.clear();
    a.parked_visits.clear();
    a.direct_visits.clear();
    a.entering.clear();
    a.next_members.clear();
    a.staying = 0;
    // Each visit is written where it is queued (see take_fold).
    const auto visit = [&](std::vector<column_visit>& into, feature_index j, std::size_t position, bool moves) {
      column_visit& v = into.emplace_back();
      v.j = j;
      v.fold_begin = static_cast<std::uint32_t>(column_folds.size());
      take_folds(j, column_folds);
      v.fold_end = static_cast<std::uint32_t>(column_folds.size());
      v.position = static_cast<std::uint32_t>(position);
      v.moves = moves;
    };
    for (feature_index j : a.members) {
      if (phi.contains(j)) continue;
      // Unparked first thing in the step, with its folds: a window follows z(j) only of features whose
      // z merely scales, and out of A this one's z is Z + its own part.
      visit(a.stale, j, 0, true);
      a.parked[j] = 0;
    }
    snapshot_parked_pending(&fold_window::parked_pending_phi);
    // One pass over φ_t; A after the step lists the parked features that stay before the others that join.
    std::size_t position = 0;
    for (feature_index j : phi) {
      const bool stays = phi_next.contains(j);
      if (!a.parked[j]) {
        visit(a.direct_visits, j, position, stays);
      } else if (stays) {  // untouched: its fold, if any, waits (parked_pending)
        ++a.staying;
        a.next_members.push_back(j);
      } else {
        visit(a.parked_visits, j, position, true);
      }
      ++position;
    }
    for (const column_visit& v : a.direct_visits)
      if (v.moves) a.next_members.push_back(v.j);
    a.shared = a.next_members.size();
    // An entering feature parked at once costs a write now and saves the full-pass write of the next step,
    // which pays off if it then stays: when fewer than half of φ_t's features leave. Where everything
    // changes nothing is parked, and the step is the full pass.
    bool park_entering = a.park_entering == entering_policy::always;
    if (a.park_entering == entering_policy::when_most_stay)
      park_entering = 2 * (phi.active_count() - a.shared) < phi.active_count();
    for (feature_index j : phi_next)
      if (!phi.contains(j)) {
        visit(a.entering, j, 0, park_entering);
        if (park_entering) a.next_members.push_back(j);
      }
    a.rebase = a.since_rebase + 1 >= a.rebase_every;
  }

  /// Slots [lo, hi) of a P-vector (or of a column).
  template <class V>
  static auto slots(V&& x, std::size_t lo, std::size_t hi) {
    return x.segment(static_cast<Eigen::Index>(lo), static_cast<Eigen::Index>(hi - lo));
  }
  auto column(feature_index j, std::size_t lo, std::size_t hi) { return slots(theta.col(j), lo, hi); }
  auto column_w(feature_index j, std::size_t lo, std::size_t hi) { return slots(secondary.col(j), lo, hi); }
  auto parked_sum(std::size_t lo, std::size_t hi) { return slots(active.sum, lo, hi); }
  auto parked_offset(std::size_t lo, std::size_t hi) { return slots(active.offset, lo, hi); }
  auto parked_sum_w(std::size_t lo, std::size_t hi) { return slots(active.sum_w, lo, hi); }
  auto parked_offset_w(std::size_t lo, std::size_t hi) { return slots(active.offset_w, lo, hi); }

  /// The common part of this step's epoch folds for the parked columns: θ̃ += α Z D_old is C −= α Z D_old
  /// (and w̃ += β Z D_old the second C's).
  void apply_common_folds(std::size_t lo, std::size_t hi) {
    for (const group_state& group : groups) {
      if (group.common_fold == 0.0) continue;
      const auto [a, m] = overlap(group, lo, hi);
      if (m == 0) continue;
      // the window the epoch's end just began, whose h is still that epoch's D
      const fold_window& newest = window(group, group.live - 1);
      const auto pending = newest.h.segment(a - static_cast<Eigen::Index>(group.begin), m).template cast<double>();
      active.offset.segment(a, m) -= (group.alpha * group.common_fold) * pending;
      if (has_secondary()) active.offset_w.segment(a, m) -= (secondary_step * group.common_fold) * pending;
    }
  }

  /// What a change-following step does first over [lo, hi): the common part of its epoch folds, and the
  /// parked columns that φ_t does not have (stale) back to θ̃.
  void begin_following_step(std::size_t lo, std::size_t hi) {
    apply_common_folds(lo, hi);
    if (active.stale.empty()) return;
    refresh_offset(lo, hi);
    for (const column_visit& visit : active.stale) {
      pass_column<true, 0, 0, false>(visit, lo, hi, false, true, nullptr, nullptr);
      if (has_secondary()) pass_column<true, 0, 0, false>(visit, lo, hi, true, true, nullptr, nullptr);
    }
  }

  /// sum_at_phi for the change-following step, after begin_following_step: φ_tᵀθ (or φ_tᵀw) into out over
  /// [lo, hi), the parked columns from S and C. It does the folds of φ_t's visits now (the pass must then
  /// skip them).
  void sum_at_phi_following(bool second_matrix, std::size_t lo, std::size_t hi, vector& out) {
    const active_columns& plan = active;
    for (const column_visit& visit : plan.parked_visits) fold_visit(visit, lo, hi);
    auto sums = slots(out, lo, hi);
    const std::size_t parked = plan.parked_visits.size() + plan.staying;
    sums = second_matrix ? parked_total_w(parked, lo, hi) : parked_total(parked, lo, hi);
    sums += parked_pending(lo, hi, second_matrix);
    for (const column_visit& visit : plan.direct_visits) {
      fold_visit(visit, lo, hi);
      sums += second_matrix ? column_w(visit.j, lo, hi) : column(visit.j, lo, hi);
    }
    add_lazy_part_at_phi(second_matrix, parked + plan.direct_visits.size(), lo, hi, out);
  }

  /// A visited column's folds over [lo, hi) (a parked column's also change S).
  void fold_visit(const column_visit& visit, std::size_t lo, std::size_t hi) {
    for (std::uint32_t k = visit.fold_begin; k < visit.fold_end; ++k) apply_fold(column_folds[k], lo, hi);
  }
  /// What a column visit does to a column of θ̃ (or, `second`, of w̃), fused into one read and one write
  /// of it: in this order, Leave: out of A (unpark); the visit's folds, if `with_folds`; Before = ±1: ±=
  /// the P-vector `before`; `into` += the column (if given); After = ±1: ±= `after`; Join: into A (park).
  /// Each weight sees the same operations in the same order as those calls one after another, so the
  /// result is the same to the bit; the column is read once instead of once per call, which is most of
  /// a visit's cost. S does not follow the folds: a column that leaves A takes them after leaving, and
  /// one that is not in A is not counted in S (plan_visits unparks every parked feature outside φ_t before
  /// it takes any fold of φ_{t+1}'s, so no fold of an entering feature is of a parked column).
  template <bool Leave, int Before, int After, bool Join>
  void pass_column(const column_visit& visit, std::size_t lo, std::size_t hi, bool second, bool with_folds,
                   const Scalar* before, Scalar* into, const Scalar* after = nullptr) {
    Scalar* column = (second ? secondary : theta).col(visit.j).data();
    double* sum = (second ? active.sum_w : active.sum).data();
    const Scalar* c = (second ? offset_now_w : offset_now).data();
    std::uint32_t k = visit.fold_begin;
    for (std::size_t g = 0, last = 1; g < groups.size(); g = last, last = g + 1) {
      const fold* f = fold_in_group(visit, k, g, with_folds);
      if (!f)  // the groups up to the next fold go through one loop
        while (last < groups.size() && !has_fold(visit, k, last, with_folds)) ++last;
      const auto [a, m] = overlap(g, last, lo, hi);
      if (m == 0) continue;
      const slice_pass<Before, After> pass{column + a, sum + a, c + a, nullptr, Scalar(0), before ? before + a : nullptr,
                                           into ? into + a : nullptr, after ? after + a : nullptr};
      if (f) {
        auto folded = pass;
        folded.h = fold_source(*f, a);
        folded.coefficient = second ? f->secondary_coefficient : f->coefficient;
        folded.template run<Leave, true, Join>(m);
      } else {
        pass.template run<Leave, false, Join>(m);
      }
    }
  }
  /// The visit's fold in group g, or null (none, or not `with_folds`); k walks the visit's folds, which
  /// are one per group at most, in group order, as g goes up.
  const fold* fold_in_group(const column_visit& visit, std::uint32_t& k, std::size_t g, bool with_folds) const {
    while (k < visit.fold_end && column_folds[k].group < g) ++k;
    return with_folds && k < visit.fold_end && column_folds[k].group == g ? &column_folds[k] : nullptr;
  }
  /// Whether the visit has a fold in group g, with k at its first fold of a group ≥ g (after fold_in_group
  /// of an earlier group).
  bool has_fold(const column_visit& visit, std::uint32_t k, std::size_t g, bool with_folds) const {
    return with_folds && k < visit.fold_end && column_folds[k].group == g;
  }
  /// The part of groups [g, last)'s slices inside [lo, hi) (contiguous: a group's slots follow the last's).
  std::pair<Eigen::Index, Eigen::Index> overlap(std::size_t g, std::size_t last, std::size_t lo, std::size_t hi) const {
    const std::size_t a = std::max(lo, groups[g].begin),
                      b = std::min(hi, groups[last - 1].begin + groups[last - 1].size);
    return {static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b > a ? b - a : 0)};
  }
  /// The window's h that fold f adds, at slot a of its group's slice.
  const Scalar* fold_source(const fold& f, Eigen::Index a) const {
    const group_state& g = groups[f.group];
    return g.windows[f.window].h.data() + (a - static_cast<Eigen::Index>(g.begin));
  }

  /// Two visits in one pass, of θ̃ (or, `second`, of w̃): a parked column that leaves A, as
  /// pass_column<true, 0, 0, false>, and a column that joins it, as pass_column<false, 0, 0, true>. Each
  /// column sees the same operations as there, but S takes the joining weight less the leaving one in one
  /// update where those take two: S is in double, so its loads and stores are a third of a visit's
  /// traffic. (S then rounds once instead of twice, so the result is not the same to the bit as the two
  /// visits.) `offset` replaces C's copy where given: GTD(λ) passes C less θ's correction, so that the
  /// leaving column takes the correction back and the joining one loses it.
  void pass_leaving_and_joining(const column_visit& leaving, bool leaving_folds, const column_visit& joining,
                                std::size_t lo, std::size_t hi, bool second = false, const Scalar* offset = nullptr) {
    matrix& weights = second ? secondary : theta;
    Scalar* out = weights.col(leaving.j).data();
    Scalar* in = weights.col(joining.j).data();
    double* sum = (second ? active.sum_w : active.sum).data();
    const Scalar* c = offset ? offset : (second ? offset_now_w : offset_now).data();
    std::uint32_t k = leaving.fold_begin, q = joining.fold_begin;
    for (std::size_t g = 0, last = 1; g < groups.size(); g = last, last = g + 1) {
      const fold* f_out = fold_in_group(leaving, k, g, leaving_folds);
      const fold* f_in = fold_in_group(joining, q, g, true);
      if (!f_out && !f_in)  // the groups up to the next fold of either column go through one loop
        while (last < groups.size() && !has_fold(leaving, k, last, leaving_folds) && !has_fold(joining, q, last, true))
          ++last;
      const auto [a, m] = overlap(g, last, lo, hi);
      if (m == 0) continue;
      pair_pass pass{out + a, in + a, sum + a, c + a, nullptr, nullptr, Scalar(0), Scalar(0)};
      if (f_out) {
        pass.h_out = fold_source(*f_out, a);
        pass.coefficient_out = second ? f_out->secondary_coefficient : f_out->coefficient;
      }
      if (f_in) {
        pass.h_in = fold_source(*f_in, a);
        pass.coefficient_in = second ? f_in->secondary_coefficient : f_in->coefficient;
      }
      if (f_out && f_in)
        pass.template run<true, true>(m);
      else if (f_out)
        pass.template run<true, false>(m);
      else if (f_in)
        pass.template run<false, true>(m);
      else
        pass.template run<false, false>(m);
    }
  }
  /// pass_leaving_and_joining over one group's slots: the pointers start at the slice.
  struct pair_pass {
    Scalar *out, *in;
    double* sum;
    const Scalar* c;
    const Scalar *h_out, *h_in;
    Scalar coefficient_out, coefficient_in;
    template <bool FoldOut, bool FoldIn>
    void run(Eigen::Index m) const {
      for (Eigen::Index i = 0; i < m; ++i) {
        Scalar x = out[i];
        const auto leaving = static_cast<double>(x);
        x -= c[i];
        if constexpr (FoldOut) x += coefficient_out * h_out[i];
        out[i] = x;
        Scalar y = in[i];
        if constexpr (FoldIn) y += coefficient_in * h_in[i];
        y += c[i];
        in[i] = y;
        sum[i] += static_cast<double>(y) - leaving;
      }
    }
  };
  /// A column's own change in one group, θ̃(j) −= coefficient × source over the group's slots (source is
  /// a P-vector); a zero coefficient is none.
  struct own_change {
    Scalar coefficient;
    const Scalar* source;
  };
  /// A visit of a column of φ_t that is not parked, fused into one read and one write of it: in this
  /// order, its folds (if `with_folds`); in each group g, the change own(g) (an own_change); `into` +=
  /// the column; and into A if the visit moves. These are the operations of fold_visit, the keep, the
  /// sum and park, one after another, in the same order, so the result is the same to the bit. θ̃ only:
  /// the learners that call it have one weight matrix.
  template <class Own>
  void pass_direct(const column_visit& visit, std::size_t lo, std::size_t hi, bool with_folds, Own&& own,
                   Scalar* into) {
    Scalar* column = theta.col(visit.j).data();
    std::uint32_t k = visit.fold_begin;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const fold* f = fold_in_group(visit, k, g, with_folds);
      const auto [a, m] = overlap(g, g + 1, lo, hi);
      if (m == 0) continue;
      const own_change change = own(g);
      slice_pass<0, 0> pass{column + a, active.sum.data() + a, offset_now.data() + a, nullptr, Scalar(0), nullptr,
                            into + a, nullptr};
      pass.own = change.source ? change.source + a : nullptr;
      pass.own_coefficient = change.coefficient;
      if (f) {
        pass.h = fold_source(*f, a);
        pass.coefficient = f->coefficient;
      }
      const bool with_own = change.coefficient != Scalar(0), join = visit.moves;
      if (f)
        with_own ? pass.template run_direct<true, true>(m, join) : pass.template run_direct<true, false>(m, join);
      else
        with_own ? pass.template run_direct<false, true>(m, join) : pass.template run_direct<false, false>(m, join);
    }
  }
  /// pass_column (and pass_direct) over one group's slots: the pointers start at the slice.
  template <int Before, int After>
  struct slice_pass {
    Scalar* column;
    double* sum;
    const Scalar *c, *h;
    Scalar coefficient;
    const Scalar* before;
    Scalar* into;
    const Scalar* after;
    const Scalar* own = nullptr;  // pass_direct's own change: x −= own_coefficient × own
    Scalar own_coefficient = Scalar(0);
    template <bool Leave, bool Fold, bool Join, bool Own = false>
    void run(Eigen::Index m) const {
      if (into)
        for (Eigen::Index i = 0; i < m; ++i) into[i] += weight<Leave, Fold, Join, Own>(i);
      else
        for (Eigen::Index i = 0; i < m; ++i) weight<Leave, Fold, Join, Own>(i);
    }
    template <bool Fold, bool Own>
    void run_direct(Eigen::Index m, bool join) const {
      join ? run<false, Fold, true, Own>(m) : run<false, Fold, false, Own>(m);
    }
    /// Weight i; returns it as `into` adds it.
    template <bool Leave, bool Fold, bool Join, bool Own = false>
    Scalar weight(Eigen::Index i) const {
      Scalar x = column[i];
      if constexpr (Leave) {
        sum[i] -= static_cast<double>(x);
        x -= c[i];
      }
      if constexpr (Fold) x += coefficient * h[i];
      if constexpr (Own) x -= own_coefficient * own[i];
      if constexpr (Before > 0) x += before[i];
      if constexpr (Before < 0) x -= before[i];
      const Scalar seen = x;
      if constexpr (After > 0) x += after[i];
      if constexpr (After < 0) x -= after[i];
      if constexpr (Join) {
        x += c[i];
        sum[i] += static_cast<double>(x);
      }
      column[i] = x;
      return seen;
    }
  };

  /// The folds that wait at parked columns, α Σ_{j∈A} pending_z(j) h per group and window (β for w), over
  /// [lo, hi): what the sums over A add, computed once a step into pending_now.
  auto parked_pending(std::size_t lo, std::size_t hi, bool second_matrix = false) {
    sum_parked_pending(lo, hi, second_matrix, false);
    return slots(std::as_const(pending_now), lo, hi);
  }
  /// parked_pending into pending_now and, with `at_phi`, the same before the folds of φ_t's parked features
  /// that leave (parked_pending_phi) into pending_phi, in one pass over each window's h: with S before they
  /// leave, pending_phi gives their sum without reading them for it.
  void sum_parked_pending(std::size_t lo, std::size_t hi, bool second_matrix, bool at_phi) {
    for (const group_state& group : groups) {
      const auto [a, m] = overlap(group, lo, hi);
      if (m == 0) continue;
      const double step = second_matrix ? secondary_step : group.alpha;
      Scalar* now = pending_now.data() + a;
      Scalar* phi = pending_phi.data() + a;
      bool first = true;  // the first window's terms are assigned, not added to zeros
      for (const fold_window& w : group.windows) {
        if (w.parked_pending_now == 0.0 && !(at_phi && w.parked_pending_phi != 0.0)) continue;
        const Scalar* h = w.h.data() + (a - static_cast<Eigen::Index>(group.begin));
        const auto at_now = static_cast<Scalar>(step * w.parked_pending_now);
        const auto before_leaving = static_cast<Scalar>(step * w.parked_pending_phi);
        if (!at_phi) {
          if (first)
            for (Eigen::Index i = 0; i < m; ++i) now[i] = at_now * h[i];
          else
            for (Eigen::Index i = 0; i < m; ++i) now[i] += at_now * h[i];
        } else if (first) {
          for (Eigen::Index i = 0; i < m; ++i) {
            now[i] = at_now * h[i];
            phi[i] = before_leaving * h[i];
          }
        } else {
          for (Eigen::Index i = 0; i < m; ++i) {
            now[i] += at_now * h[i];
            phi[i] += before_leaving * h[i];
          }
        }
        first = false;
      }
      if (first) {
        std::fill(now, now + m, Scalar(0));
        if (at_phi) std::fill(phi, phi + m, Scalar(0));
      }
    }
  }

  /// C += keep, and its copy in the scalar type, in one pass (refresh_offset's, for a learner with one
  /// weight matrix, where the step changes C by its keep).
  void add_keep_to_offset(std::size_t lo, std::size_t hi) {
    double* c = active.offset.data();
    Scalar* c_now = offset_now.data();
    const Scalar* k = keep.data();
    for (std::size_t i = lo; i < hi; ++i) {
      c[i] += static_cast<double>(k[i]);
      c_now[i] = static_cast<Scalar>(c[i]);
    }
  }
  /// C in the scalar type over [lo, hi), after each change of C: the column writes add or subtract it
  /// without a conversion per weight. A column then holds θ̃ + fl(C) rounded once, as it would hold θ̃ + C.
  void refresh_offset(std::size_t lo, std::size_t hi) {
    slots(offset_now, lo, hi) = parked_offset(lo, hi).template cast<Scalar>();
    if (has_secondary()) slots(offset_now_w, lo, hi) = parked_offset_w(lo, hi).template cast<Scalar>();
  }
  auto scalar_offset(std::size_t lo, std::size_t hi) const { return slots(offset_now, lo, hi); }
  auto scalar_offset_w(std::size_t lo, std::size_t hi) const { return slots(offset_now_w, lo, hi); }

  /// Takes column j out of A: stored = θ̃, and S no longer counts it (in both matrices).
  void unpark(feature_index j, std::size_t lo, std::size_t hi) {
    auto stored = column(j, lo, hi);
    parked_sum(lo, hi) -= stored.template cast<double>();
    stored -= scalar_offset(lo, hi);
    if (!has_secondary()) return;
    auto stored_w = column_w(j, lo, hi);
    parked_sum_w(lo, hi) -= stored_w.template cast<double>();
    stored_w -= scalar_offset_w(lo, hi);
  }
  /// Puts column j into A: stored = θ̃ + C, counted in S (in both matrices).
  void park(feature_index j, std::size_t lo, std::size_t hi) {
    auto stored = column(j, lo, hi);
    stored += scalar_offset(lo, hi);
    parked_sum(lo, hi) += stored.template cast<double>();
    if (!has_secondary()) return;
    auto stored_w = column_w(j, lo, hi);
    stored_w += scalar_offset_w(lo, hi);
    parked_sum_w(lo, hi) += stored_w.template cast<double>();
  }

  /// Σ over the parked columns of θ̃ (count of them: `parked`), from S and C; and of w̃.
  auto parked_total(std::size_t parked, std::size_t lo, std::size_t hi) {
    return (parked_sum(lo, hi) - static_cast<double>(parked) * parked_offset(lo, hi)).template cast<Scalar>();
  }
  auto parked_total_w(std::size_t parked, std::size_t lo, std::size_t hi) {
    return (parked_sum_w(lo, hi) - static_cast<double>(parked) * parked_offset_w(lo, hi)).template cast<Scalar>();
  }

  /// The rebase at the end of a step: the parked columns (A after the step) become θ̃ + 0, C = 0, and S
  /// is summed afresh, so that neither C's growth nor S's rounding accumulates.
  void rebase_parked(std::size_t lo, std::size_t hi) {
    rebase_matrix(theta, active.sum, active.offset, offset_now, lo, hi);
    if (has_secondary()) rebase_matrix(secondary, active.sum_w, active.offset_w, offset_now_w, lo, hi);
  }
  void rebase_matrix(matrix& stored, Eigen::VectorXd& sums, Eigen::VectorXd& offset, vector& scalar_offset,
                     std::size_t lo, std::size_t hi) {
    auto sum = slots(sums, lo, hi);
    const auto c = slots(scalar_offset, lo, hi);
    sum.setZero();
    for (feature_index j : active.next_members) {
      auto column = slots(stored.col(j), lo, hi);
      column -= c;
      sum += column.template cast<double>();
    }
    slots(offset, lo, hi).setZero();
    slots(scalar_offset, lo, hi).setZero();
  }

  /// Outside a step: every parked column becomes θ̃ and A empty (for synchronise, and for a caller
  /// about to write the stored weights).
  void unpark_all() {
    if (active.empty()) return;
    urgent.clear();  // their folds first (see plan_visits' stale features)
    for (feature_index j : active.members) take_folds(j, urgent);
    for_each_range([&](std::size_t lo, std::size_t hi) {
      for (const fold& f : urgent) apply_fold(f, lo, hi, false);  // S is cleared below
      refresh_offset(lo, hi);
      for (feature_index j : active.members) unpark(j, lo, hi);
      parked_offset(lo, hi).setZero();
      parked_sum(lo, hi).setZero();
      if (has_secondary()) {
        parked_offset_w(lo, hi).setZero();
        parked_sum_w(lo, hi).setZero();
      }
    });
    for (feature_index j : active.members) active.parked[j] = 0;
    active.members.clear();
    for (group_state& group : groups)
      for (fold_window& w : group.windows) w.parked_pending = w.parked_pending_now = 0.0;
  }

  /// φ_tᵀθ (or φ_tᵀw, for the second matrix) into out over slots [lo, hi), for a learner that needs it
  /// before its pass: after the trace took in φ_t, before θ̃ made up for it. It folds φ_t's pending epochs
  /// now (the pass then skips them, from next_fold on) and adds the lazy part, step (Σz − |φ| Δz) D.
  void sum_at_phi(bool second_matrix, const sparse_features& phi, std::size_t& next_fold, std::size_t lo,
                  std::size_t hi, vector& out) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    const matrix& stored = second_matrix ? secondary : theta;
    auto sums = out.segment(first, count);
    sums.setZero();
    for (feature_index j : phi) {
      fold_column(j, next_fold, lo, hi);
      sums += stored.col(j).segment(first, count);
    }
    add_lazy_part_at_phi(second_matrix, phi.active_count(), lo, hi, out);
  }

  /// The lazy part of φ_tᵀθ (or of φ_tᵀw) before the trace took in φ_t, α (Σz − |φ| Δz) D, added to out.
  void add_lazy_part_at_phi(bool second_matrix, std::size_t phi_count, std::size_t lo, std::size_t hi,
                            vector& out) const {
    for (const group_state& group : groups) {
      const auto [a, m] = overlap(group, lo, hi);
      if (m == 0) continue;
      const double before = group.sum_phi - static_cast<double>(phi_count) * group.increment;
      const double step = second_matrix ? secondary_step : group.alpha;
      out.segment(a, m) += static_cast<Scalar>(step * before) * d.segment(a, m);
    }
  }

  /// The keep vector: α Δz D in each group's slice of [lo, hi), what θ̃ loses at each feature of φ_t so that
  /// θ stays the same while z grows there, with the Δz of every feature of an accumulating or dutch trace
  /// (of the replacing trace, that of a feature of φ_t that was in φ_{t−1}).
  void set_keep(std::size_t lo, std::size_t hi) {
    for (const group_state& group : groups) {
      const auto [a, m] = overlap(group, lo, hi);
      if (m) keep.segment(a, m) = static_cast<Scalar>(group.alpha * group.common_change) * d.segment(a, m);
    }
  }
};

}  // namespace detail
}  // namespace nexting
