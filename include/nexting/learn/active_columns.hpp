#pragma once
// The change-following step (issue 14): a step that read-modify-writes the weight columns of the features
// that change between φ_t and φ_{t+1}, not of every active feature.
//
// Why it is possible. Every column j of φ_t gets the same P-vector at step t: θ̃(j) −= keep_t (bank_core.hpp,
// the lazy trace's α Δz D). So keep a set A ⊆ φ_t of "parked" features whose stored columns are offset by
// one running P-vector C:
//   θ̃(j) = stored(j) − C   for j ∈ A,      θ̃(j) = stored(j) otherwise,
// and apply a common adjustment to all of A as C += keep, in O(P). With S = Σ_{j∈A} stored(j), also a
// P-vector, the sum of A's columns is Σ_{j∈A} θ̃(j) = S − |A| C, in O(P).
//
// A step from φ_t to φ_{t+1} then touches
//   - a parked feature that leaves (in A, not in φ_{t+1}): materialised, stored(j) −= C, and removed from S;
//   - a feature of φ_t not parked: its keep applied directly (today's write); if it stays into φ_{t+1} it
//     is parked in the same write, stored(j) += C, and added to S;
//   - a feature that enters (in φ_{t+1}, not in φ_t): parked, stored(j) += C, when fewer than half of φ_t's
//     features leave (it is then likely to stay, and parking it now saves the next step's write); otherwise
//     read for φ_{t+1}ᵀθ̃, as today;
// and leaves the parked features that stay untouched. After the step A = φ_{t+1}, or φ_t ∩ φ_{t+1} where
// most features changed. On a stream where every feature changes each step, A stays empty and the step
// is today's full pass exactly.
//
// Epochs. When a trace group starts a new epoch, θ̃ takes in the old epoch's α z(j) D_old at every feature
// of its trace. For j ∈ A this is split into a common part α Z D_old, applied to C, and the rest
// α (z(j) − Z) D_old, the column's own fold. That waits, as a feature's fold outside φ does: it is done
// when the feature leaves, or in the background, spread over the epoch (so that no step pays for them
// all), and until then the sums over A take it in O(P) from Σ_{j∈A} (z(j) − Z). Z is the trace value of a
// feature that has been active since the group's last cut, so the rest is zero for every feature that
// has (a γ = 0 or ρ = 0 group folds only the features that entered).
//
// A learner with a second weight matrix (GTD(λ)'s w) parks the same features in both, with a C and an S
// of its own for w.
//
// Rounding. stored = θ̃ + C and S are exact up to one rounding per write, but C grows with the steps:
// every `rebase_every` steps the parked columns are materialised, C = 0 and S is summed afresh, so the
// error stays bounded. docs/performance.md gives the measured error over 1,000,000 steps. C and S are
// kept in double whatever the bank's scalar type.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/io/binary.hpp"

namespace nexting {

/// A column the change-following step touches: feature j, its folds column_folds[fold_begin, fold_end),
/// and whether it leaves A (for a parked feature) or joins A (for one that is not).
struct column_visit {
  feature_index j;
  std::uint32_t fold_begin, fold_end;
  std::uint32_t position;  // j's place in φ_t, for a feature of φ_t (where the replacing trace keeps its Δz)
  bool moves;
};

/// When the change-following step parks a feature that enters φ_{t+1}, so that the next step need not write
/// it: a learner whose next step gives that feature its own change (the replacing trace) never does.
enum class entering_policy {
  when_most_stay,  ///< when fewer than half of φ_t's features leave (TD(λ), true-online TD(λ))
  never,           ///< the replacing trace: an entering feature's next Δz(j) is its own
  always,          ///< the gradient-TD learners, which write every column of φ_{t+1} anyway
};

struct active_columns {
  using accumulator = Eigen::VectorXd;

  bool enabled = false;            // the learner and its parameters use the change-following step
  entering_policy park_entering = entering_policy::when_most_stay;
  std::uint64_t rebase_every = 0;  // steps between materialisations of A
  std::uint64_t since_rebase = 0;
  std::vector<std::uint8_t> parked;   // j ∈ A (n)
  std::vector<feature_index> members;  // A
  accumulator offset, sum;             // C and S (P)
  accumulator offset_w, sum_w;         // the same for a second weight matrix (P, or empty without one)

  // The plan of the current step, made on the calling thread (bank_core::schedule_folds).
  std::vector<column_visit> stale;         // A ∖ φ_t: the previous step's φ_{t+1} was not this φ_t
  std::vector<column_visit> parked_visits;  // A ∩ φ_t that leave
  std::vector<column_visit> direct_visits;  // φ_t ∖ A (moves = joins A)
  std::vector<column_visit> entering;       // φ_{t+1} ∖ φ_t (moves = parked at once)
  std::size_t staying = 0;                  // |A ∩ φ_t ∩ φ_{t+1}|
  std::size_t shared = 0;                   // |φ_t ∩ φ_{t+1}|
  std::vector<feature_index> next_members;  // A after the step
  bool rebase = false;                      // materialise A at the end of this step

  void resize(std::size_t p, std::size_t n, bool second_matrix) {
    parked.assign(n, 0);
    for (auto* list : {&members, &next_members}) list->reserve(n);
    for (auto* list : {&stale, &parked_visits, &direct_visits, &entering}) list->reserve(n);
    offset.setZero(static_cast<Eigen::Index>(p));
    sum.setZero(static_cast<Eigen::Index>(p));
    const auto p_second = static_cast<Eigen::Index>(second_matrix ? p : 0);
    offset_w.setZero(p_second);
    sum_w.setZero(p_second);
    members.clear();
  }
  void reset() {
    for (feature_index j : members) parked[j] = 0;
    members.clear();
    for (accumulator* x : {&offset, &sum, &offset_w, &sum_w}) x->setZero();
    since_rebase = 0;
  }
  bool empty() const { return members.empty(); }

  /// After the step's P-wide work: A becomes next_members. Only the features that the plan moves change
  /// their mark (the stale ones were unmarked when planned): A less the parked visits, with the visits
  /// that join, is next_members.
  void advance() {
    for (const column_visit& visit : parked_visits) parked[visit.j] = 0;
    for (const auto* visits : {&direct_visits, &entering})
      for (const column_visit& visit : *visits)
        if (visit.moves) parked[visit.j] = 1;
    members.swap(next_members);
    since_rebase = rebase ? 0 : since_rebase + 1;
  }

  /// The state of `from`, a bank's of the same size, into this one's buffers (no reallocation).
  void assign(const active_columns& from) {
    reset();
    members.assign(from.members.begin(), from.members.end());  // within the reserved n
    for (feature_index j : members) parked[j] = 1;
    since_rebase = from.since_rebase;
    offset = from.offset;
    sum = from.sum;
    offset_w = from.offset_w;
    sum_w = from.sum_w;
  }

  /// Saved with the bank's state, so that a restored bank continues bit for bit.
  void save(io::byte_writer& out) const {
    out.put_vector(members);
    out.put<std::uint64_t>(since_rebase);
    out.put_array(offset.data(), static_cast<std::size_t>(offset.size()));
    out.put_array(sum.data(), static_cast<std::size_t>(sum.size()));
    if (offset_w.size() == 0) return;
    out.put_array(offset_w.data(), static_cast<std::size_t>(offset_w.size()));
    out.put_array(sum_w.data(), static_cast<std::size_t>(sum_w.size()));
  }
  void restore(io::byte_reader& in, std::size_t n) {
    for (feature_index j : members) parked[j] = 0;
    members = in.get_vector<feature_index>(n, "the parked features");
    members.reserve(n);
    for (feature_index j : members) {
      detail::require(j < n, "learner_bank state: a parked feature is out of range");
      detail::require(!parked[j], "learner_bank state: feature ", j, " is parked twice");
      parked[j] = 1;
    }
    since_rebase = in.get<std::uint64_t>("the steps since the last rebase");
    in.get_array(offset.data(), static_cast<std::size_t>(offset.size()), "the parked columns' offset");
    in.get_array(sum.data(), static_cast<std::size_t>(sum.size()), "the parked columns' sum");
    if (offset_w.size() > 0) {
      in.get_array(offset_w.data(), static_cast<std::size_t>(offset_w.size()), "the parked columns' second offset");
      in.get_array(sum_w.data(), static_cast<std::size_t>(sum_w.size()), "the parked columns' second sum");
    }
    detail::require(offset.allFinite() && sum.allFinite() && offset_w.allFinite() && sum_w.allFinite(),
                    "learner_bank state: the parked columns' sums are not finite");
  }
};

}  // namespace nexting
