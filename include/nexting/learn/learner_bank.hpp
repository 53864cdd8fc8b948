#pragma once
// P general value functions learned in parallel by linear TD(λ) (td_lambda.hpp), held as a structure
// of arrays so that a step costs O(active features × P), not O(n × P).
//
// Layout. The weights are an P×n column-major matrix: column j holds the weights of feature j for all
// P GVFs side by side, so each active feature is one contiguous, vectorisable row operation. The GVFs
// are stored grouped by trace (internal slots), so a trace group owns a contiguous slice of every column;
// the public API speaks in the user's GVF order and the bank permutes at its edges.
//
// Lazy traces. An accumulating trace is nonzero on every feature seen in the recent past, so updating
// θ += αδe literally touches far more than the active features. Instead each trace group g keeps
//   e_t = B_t z_t,           B_t = Π_{k ≤ t} γ_k λ  (a scalar),  z_t = z_{t−1} + φ_t / B_t,
// and each GVF i of the group keeps D^i_t = Σ_{s ≤ t} δ^i_s B_s. The true weights are then
//   θ^i(j) = θ̃^i(j) + α z(j) D^i,
// with θ̃ what is stored. Equation 3's update of every feature becomes D^i += δ^i B_t (O(1) per GVF),
// and keeping θ unchanged while z(j) grows at the active features costs θ̃^i(j) −= α D^i / B_t there.
// When B_t would drop below td_lambda::renormalise_below (or γ_t λ = 0), the group starts a new epoch:
// z is rescaled by B_t, B = 1 and D = 0, and the old epoch's (z, D) become "pending", to be folded
// into θ̃ as θ̃(j) += α z_old(j) D_old. A feature of φ_t or φ_{t+1} is folded in the same pass that reads
// it; the others a few per step, spread so that the old epoch is done before the next one ends, so no
// step pays for the whole trace at once. This is exact in exact arithmetic; the tests hold it to a
// textbook dense implementation.
//
// One step reads θ̃ once at each feature of φ_t ∪ φ_{t+1} and writes it at φ_t: less traffic than a
// read pass over φ_{t+1} and an update pass over φ_t. With OpenMP (-fopenmp), set_threads(k) splits
// the P GVFs into k contiguous ranges, one per thread, for all the P-wide work.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/core/threads.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/td_lambda.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace nexting {

/// Thrown by learner_bank::step when a GVF's prediction or TD error stops being finite (a step size too
/// large for its cumulant's scale, or an overflow). The step has been taken: the bank holds the diverged
/// values, so reset() it or restore a checkpoint before going on.
class divergence_error : public std::runtime_error {
 public:
  divergence_error(const std::string& message, std::size_t gvf, std::uint64_t step)
      : std::runtime_error(message), gvf_(gvf), step_(step) {}
  /// The first GVF (user order) found non-finite.
  std::size_t gvf() const noexcept { return gvf_; }
  /// The step that diverged, counted from 0 (steps() − 1 afterwards).
  std::uint64_t step() const noexcept { return step_; }

 private:
  std::size_t gvf_;
  std::uint64_t step_;
};

template <class Scalar>
class learner_bank {
  static_assert(std::is_floating_point_v<Scalar>, "learner_bank's Scalar must be float or double");

 public:
  using scalar_type = Scalar;
  using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using parameters = td_lambda;

  /// P = group_of.size() GVFs over n = feature_dimension features; GVF i uses trace groups[group_of[i]].
  learner_bank(std::size_t feature_dimension, std::vector<trace_group> groups, const std::vector<std::size_t>& group_of,
               td_lambda params)
      : n_(feature_dimension), params_(params) {
    params_.validate();
    if (params_.renormalise_below == 0.0) params_.renormalise_below = default_renormalise_below<Scalar>();
    detail::require(n_ > 0 && n_ <= sparse_features::max_dimension, "learner_bank: feature dimension must be in [1, ",
                    sparse_features::max_dimension, "], got ", n_);
    detail::require(!group_of.empty(), "learner_bank: there must be at least one GVF");
    detail::require(!groups.empty(), "learner_bank: there must be at least one trace group");
    for (const trace_group& group : groups) group.validate();
    for (std::size_t i = 0; i < group_of.size(); ++i)
      detail::require(group_of[i] < groups.size(), "learner_bank: GVF ", i, " names trace group ", group_of[i],
                      " but there are only ", groups.size());

    // Internal slots: the GVFs of group 0 first, then group 1, ..., each in user order.
    const std::size_t p = group_of.size();
    detail::checked_bytes("learner_bank: the weights", sizeof(Scalar), {p, n_});
    detail::checked_bytes("learner_bank: the traces", sizeof(double), {groups.size(), n_, 2});
    slot_of_.resize(p);
    user_of_.reserve(p);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      group_state state;
      state.spec = groups[g];
      state.begin = user_of_.size();
      for (std::size_t i = 0; i < p; ++i)
        if (group_of[i] == g) {
          slot_of_[i] = user_of_.size();
          user_of_.push_back(i);
        }
      state.size = user_of_.size() - state.begin;
      state.z.assign(n_, 0.0);
      state.pending_z.assign(n_, 0.0);
      state.support.reserve(n_);  // so that a step never grows them
      state.pending.reserve(n_);
      state.pending_d.setZero(static_cast<Eigen::Index>(state.size));
      groups_.push_back(std::move(state));
    }
    group_of_ = group_of;

    theta_.setZero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(n_));
    background_folds_.reserve(n_);
    urgent_.reserve(n_);
    for (vector* v : {&d_, &w_, &v_, &v_next_, &r_, &delta_, &predictions_, &td_errors_}) v->setZero(p);
    reset();
  }

  /// All P GVFs share one trace group.
  learner_bank(std::size_t feature_dimension, std::size_t gvf_count, trace_group group, td_lambda params)
      : learner_bank(feature_dimension, {group}, std::vector<std::size_t>(gvf_count, 0), params) {}

  /// Zero weights and traces, as at construction.
  void reset() {
    theta_.setZero();
    d_.setZero();
    predictions_.setZero();
    td_errors_.setZero();
    for (group_state& group : groups_) {
      for (feature_index j : group.support) group.z[j] = 0.0;
      group.support.clear();
      for (feature_index j : group.pending) group.pending_z[j] = 0.0;
      group.pending.clear();
      group.pending_cursor = 0;
      group.scale = 1.0;
      group.gamma_t = 0.0;  // e_{−1} = 0, so γ_0 never matters
    }
    steps_ = 0;
  }

  /// One step of TD(λ) for every GVF, from φ_t to φ_{t+1} with cumulants r_{t+1} (user order, size P).
  /// Every trace group must have a constant γ; otherwise pass γ_{t+1} with the four-argument form.
  void step(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants) {
    for (std::size_t g = 0; g < groups_.size(); ++g)
      detail::require(groups_[g].spec.constant_gamma.has_value(), "learner_bank: trace group ", g,
                      " has a state-dependent gamma; pass gamma_{t+1} for every group to step()");
    check_step(phi, phi_next, cumulants);
    for (group_state& group : groups_) group.gamma_next = *group.spec.constant_gamma;
    step_unchecked(phi, phi_next, cumulants);
  }

  /// As above, with γ_{t+1} of every trace group (size group_count()). For a group with a constant γ
  /// the value must equal that constant.
  void step(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants,
            const Eigen::Ref<const vector>& next_gammas) {
    check_step(phi, phi_next, cumulants);
    check_next_gammas(next_gammas);
    step_trusted(phi, phi_next, cumulants, next_gammas);
  }

  /// step() without its checks, for a caller that made its arguments itself and knows they fit: φ_t and
  /// φ_{t+1} of dimension n, P finite cumulants and one γ_{t+1} in [0, 1] per trace group, equal to the
  /// group's γ where that is constant. The pipeline checks its input once, at its edge, and then calls this.
  void step_trusted(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants,
                    const Eigen::Ref<const vector>& next_gammas) {
    for (std::size_t g = 0; g < groups_.size(); ++g)
      groups_[g].gamma_next = static_cast<double>(next_gammas[static_cast<Eigen::Index>(g)]);
    step_unchecked(phi, phi_next, cumulants);
  }

  /// Throws, as step() would, unless next_gammas holds a valid γ_{t+1} for every trace group: one per
  /// group, each finite and in [0, 1], and equal to the group's γ where that is constant. (For callers
  /// that check a whole batch before its first step.)
  void check_next_gammas(const Eigen::Ref<const vector>& next_gammas) const {
    detail::require(static_cast<std::size_t>(next_gammas.size()) == groups_.size(), "learner_bank: got ",
                    next_gammas.size(), " values of gamma_{t+1}, expected one per trace group (", groups_.size(), ")");
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      const double gamma = static_cast<double>(next_gammas[static_cast<Eigen::Index>(g)]);
      detail::require(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0, "learner_bank: gamma_{t+1} of trace group ",
                      g, " must be a finite number in [0, 1], got ", gamma);
      const auto& constant = groups_[g].spec.constant_gamma;
      detail::require(!constant || gamma == static_cast<double>(static_cast<Scalar>(*constant)),
                      "learner_bank: trace group ", g, " has constant gamma ", constant.value_or(0.0), " but got ", gamma);
    }
  }

  /// v_{t+1} = φ_{t+1}ᵀθ_{t+1} for every GVF, after the last step (user order).
  const vector& predictions() const noexcept { return predictions_; }
  /// δ_t of the last step for every GVF (user order).
  const vector& td_errors() const noexcept { return td_errors_; }

  /// φᵀθ^i for every GVF i (user order) into out (size P).
  void predict(const sparse_features& phi, Eigen::Ref<vector> out) const {
    check_features(phi, "phi");
    detail::require(static_cast<std::size_t>(out.size()) == size(), "learner_bank: the output has size ", out.size(),
                    ", expected ", size());
    vector sums = vector::Zero(static_cast<Eigen::Index>(size()));
    for (feature_index j : phi) sums += theta_.col(j);
    for (const group_state& group : groups_) {
      segment(sums, group) += segment(d_, group) * z_sum(group, phi);
      for (feature_index j : phi)
        if (group.pending_z[j] != 0.0)
          segment(sums, group) += static_cast<Scalar>(params_.alpha * group.pending_z[j]) * group.pending_d;
    }
    for (std::size_t k = 0; k < size(); ++k) out[static_cast<Eigen::Index>(user_of_[k])] = sums[static_cast<Eigen::Index>(k)];
  }
  vector predict(const sparse_features& phi) const {
    vector out(static_cast<Eigen::Index>(size()));
    predict(phi, out);
    return out;
  }

  /// θ^i, the n weights of GVF i.
  vector weights(std::size_t i) const {
    const std::size_t k = slot_of_[checked_gvf(i)];
    const group_state& group = groups_[group_of_[i]];
    vector theta = theta_.row(static_cast<Eigen::Index>(k)).transpose();
    const double d = static_cast<double>(d_[static_cast<Eigen::Index>(k)]);
    for (feature_index j : group.support) theta[j] += static_cast<Scalar>(params_.alpha * group.z[j] * d);
    const double pending_d = static_cast<double>(group.pending_d[static_cast<Eigen::Index>(k - group.begin)]);
    for (feature_index j : group.pending)
      theta[j] += static_cast<Scalar>(params_.alpha * group.pending_z[j] * pending_d);
    return theta;
  }

  /// Folds the lazy parts of every trace into the stored state: afterwards stored_weights() holds θ
  /// exactly (column j: feature j's weights, rows in storage order, see storage_slot) and trace(g) holds
  /// e exactly, until the next step. The learning itself is unchanged (this is the renormalisation a step
  /// does when B_t gets small, done now and for every group). Costs O(trace support × P), like a dense step.
  void synchronise() {
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      start_epoch(g, groups_[g].scale);
      finish_pending(g);
    }
  }

  /// θ̃, the stored P×n weights: column j holds feature j, row storage_slot(i) holds GVF i. The true
  /// weights are θ̃ plus the lazy trace terms (see the header comment): equal to θ̃ after synchronise().
  /// Adding Δ to an entry adds Δ to that weight at any time; predictions() are updated by the next step.
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& stored_weights() const noexcept { return theta_; }
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& stored_weights() noexcept { return theta_; }
  /// The row of stored_weights() that holds GVF i (GVFs are stored grouped by trace).
  std::size_t storage_slot(std::size_t i) const {
    return slot_of_[checked_gvf(i)];
  }
  /// The stored trace z of group g (n values): the trace is e = trace_scale(g) × z, and z = e after
  /// synchronise().
  const std::vector<double>& trace(std::size_t g) const { return groups_[checked_group(g)].z; }
  double trace_scale(std::size_t g) const { return groups_[checked_group(g)].scale; }

  /// Everything a step depends on, as bytes: the configuration (to check on restore), the stored weights,
  /// the lazy traces with their scales and unfinished folds, and the step counter. Restoring it into a bank
  /// of the same configuration continues bit for bit as this bank would. (Threads are not saved.)
  std::string save_state() const {
    io::byte_writer configuration, out;
    write_configuration(configuration);
    out.put_string(configuration.bytes());
    out.put<std::uint64_t>(steps_);
    out.put_array(theta_.data(), static_cast<std::size_t>(theta_.size()));
    for (const vector* v : {&d_, &predictions_, &td_errors_}) out.put_array(v->data(), static_cast<std::size_t>(v->size()));
    for (const group_state& g : groups_) {
      out.put(g.scale);
      out.put(g.gamma_t);
      out.put_vector(g.z);
      out.put_vector(g.support);
      out.put_array(g.pending_d.data(), static_cast<std::size_t>(g.pending_d.size()));
      out.put_vector(g.pending_z);
      out.put_vector(g.pending);
      out.put<std::uint64_t>(g.pending_cursor);
    }
    return std::move(out.bytes());
  }

  /// Restores a save_state() of a bank with the same features, GVFs, trace groups and parameters. Throws
  /// invalid_input, leaving this bank unchanged, if the bytes are truncated, inconsistent or come from a
  /// bank of another configuration.
  void restore_state(const std::string& bytes) {
    io::byte_reader in(bytes, "learner_bank state");
    io::byte_writer mine;
    write_configuration(mine);
    const std::string theirs = in.get_string(mine.bytes().size(), "the configuration");
    detail::require(theirs == mine.bytes(), "learner_bank state: it was saved by a bank with other features, GVFs, "
                                           "trace groups or parameters");
    learner_bank copy(*this);  // filled, then swapped in: on error this bank is untouched
    copy.steps_ = in.get<std::uint64_t>("the step counter");
    in.get_array(copy.theta_.data(), static_cast<std::size_t>(copy.theta_.size()), "the weights");
    for (vector* v : {&copy.d_, &copy.predictions_, &copy.td_errors_})
      in.get_array(v->data(), static_cast<std::size_t>(v->size()), "a per-GVF vector");
    for (group_state& g : copy.groups_) {
      g.scale = in.get<double>("a trace scale");
      g.gamma_t = in.get<double>("a trace's gamma_t");
      detail::require(std::isfinite(g.scale) && g.scale > 0.0 && g.scale <= 1.0 && g.gamma_t >= 0.0 && g.gamma_t <= 1.0,
                      "learner_bank state: a trace scale or gamma is out of range");
      in.get_array(g.z.data(), n_, "a trace");
      g.support = in.get_vector<feature_index>(n_, "a trace's support");
      in.get_array(g.pending_d.data(), static_cast<std::size_t>(g.pending_d.size()), "a pending D");
      in.get_array(g.pending_z.data(), n_, "a pending trace");
      g.pending = in.get_vector<feature_index>(n_, "the pending features");
      g.pending_cursor = static_cast<std::size_t>(in.get<std::uint64_t>("the pending cursor"));
      detail::require(g.pending_cursor <= g.pending.size(), "learner_bank state: the pending cursor is out of range");
      for (feature_index j : g.support) detail::require(j < n_, "learner_bank state: a trace index is out of range");
      for (feature_index j : g.pending) detail::require(j < n_, "learner_bank state: a pending index is out of range");
      g.support.reserve(n_);
      g.pending.reserve(n_);
    }
    in.finish();
    take_state(copy);
  }

  /// Threads for the P-wide work of each step. More than 1 needs a build with OpenMP (-fopenmp).
  void set_threads(std::size_t threads) {
    detail::require_threads(threads, "learner_bank");
    threads_ = threads;
  }
  std::size_t threads() const noexcept { return threads_; }
  /// The most threads set_threads accepts: 256 with OpenMP, 1 without.
  static std::size_t max_threads() { return detail::max_threads(); }

  /// P, the number of GVFs.
  std::size_t size() const noexcept { return user_of_.size(); }
  /// n, the number of features.
  std::size_t feature_dimension() const noexcept { return n_; }
  std::size_t group_count() const noexcept { return groups_.size(); }
  const trace_group& group(std::size_t g) const { return groups_[checked_group(g)].spec; }
  /// The trace group of GVF i.
  std::size_t group_of(std::size_t i) const { return group_of_[checked_gvf(i)]; }
  const td_lambda& params() const noexcept { return params_; }
  /// Steps since construction or reset.
  std::uint64_t steps() const noexcept { return steps_; }
  /// Features on which trace group g's trace is currently nonzero.
  std::size_t trace_support(std::size_t g) const { return groups_[checked_group(g)].support.size(); }

 private:
  struct group_state {
    trace_group spec;
    std::size_t begin = 0, size = 0;  // the group's internal slots
    double scale = 1.0;               // B_t
    double gamma_t = 0.0;             // γ_t: the γ_{t+1} of the previous step
    double gamma_next = 0.0;          // γ_{t+1} of the current step
    std::vector<double> z;            // the scaled trace, e = B z (dense, n)
    std::vector<feature_index> support;  // the j with z(j) ≠ 0
    // The previous epoch, still being folded: θ(j) also holds α pending_z(j) pending_d.
    vector pending_d;                    // D at the end of that epoch (size `size`)
    std::vector<double> pending_z;       // its z where not yet folded, else 0 (dense, n)
    std::vector<feature_index> pending;  // the j that may still have pending_z(j) ≠ 0
    std::size_t pending_cursor = 0;      // pending[0, cursor) are folded
    Scalar z_phi = 0, z_next = 0;        // α Σ z over φ_t and φ_{t+1}, this step
  };

  /// θ̃(j) += coefficient × pending_d over group g's slice: the fold of one feature's old epoch.
  struct fold {
    feature_index j;
    std::uint32_t group;
    Scalar coefficient;
  };

  std::size_t checked_gvf(std::size_t i) const {
    detail::require(i < size(), "learner_bank: GVF index ", i, " is out of range for ", size(), " GVFs");
    return i;
  }
  std::size_t checked_group(std::size_t g) const {
    detail::require(g < groups_.size(), "learner_bank: trace group ", g, " is out of range for ", groups_.size(),
                    " trace groups");
    return g;
  }

  static auto segment(vector& v, const group_state& g) {
    return v.segment(static_cast<Eigen::Index>(g.begin), static_cast<Eigen::Index>(g.size));
  }
  static auto segment(const vector& v, const group_state& g) {
    return v.segment(static_cast<Eigen::Index>(g.begin), static_cast<Eigen::Index>(g.size));
  }

  /// α Σ_{j∈φ} z(j): with D^i it gives the lazy part of φᵀθ^i.
  Scalar z_sum(const group_state& group, const sparse_features& phi) const {
    double sum = 0.0;
    for (feature_index j : phi) sum += group.z[j];
    return static_cast<Scalar>(params_.alpha * sum);
  }

  void check_features(const sparse_features& phi, const char* name) const {
    detail::require(phi.dimension() == n_, "learner_bank: ", name, " has dimension ", phi.dimension(),
                    ", the bank has ", n_, " features");
  }

  void check_step(const sparse_features& phi, const sparse_features& phi_next,
                  const Eigen::Ref<const vector>& cumulants) const {
    check_features(phi, "phi_t");
    check_features(phi_next, "phi_{t+1}");
    detail::require(static_cast<std::size_t>(cumulants.size()) == size(), "learner_bank: got ", cumulants.size(),
                    " cumulants, expected one per GVF (", size(), ")");
    for (Eigen::Index i = 0; i < cumulants.size(); ++i)
      detail::require(std::isfinite(cumulants[i]), "learner_bank: the cumulant of GVF ", i, " is not finite (",
                      cumulants[i], ")");
  }

  /// Runs work(lo, hi) over the internal slots [0, P), split into one contiguous range per thread.
  template <class Work>
  void for_each_range(Work&& work) const {
    const std::size_t p = size();
#ifdef _OPENMP
    if (threads_ > 1) {
#pragma omp parallel num_threads(static_cast<int>(threads_))
      {
        const auto k = static_cast<std::size_t>(omp_get_thread_num());
        const auto count = static_cast<std::size_t>(omp_get_num_threads());
        // Boundaries on 64-byte lines, so that no two threads write the same cache line.
        constexpr std::size_t line = 64 / sizeof(Scalar);
        const auto bound = [&](std::size_t m) { return m == count ? p : std::min(p, p * m / count / line * line); };
        work(bound(k), bound(k + 1));
      }
      return;
    }
#endif
    work(std::size_t{0}, p);
  }

  /// The part of group g's slice inside [lo, hi), as (first slot, count).
  static std::pair<Eigen::Index, Eigen::Index> overlap(const group_state& g, std::size_t lo, std::size_t hi) {
    const std::size_t a = std::max(lo, g.begin), b = std::min(hi, g.begin + g.size);
    return {static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b > a ? b - a : 0)};
  }

  void apply_fold(const fold& f, std::size_t lo, std::size_t hi) {
    const group_state& g = groups_[f.group];
    const auto [first, count] = overlap(g, lo, hi);
    if (count == 0) return;
    theta_.col(f.j).segment(first, count) +=
        f.coefficient * g.pending_d.segment(first - static_cast<Eigen::Index>(g.begin), count);
  }

  /// Queues the fold of feature j's old epoch in every group that has one, and marks it done.
  void take_folds(feature_index j, std::vector<fold>& into) {
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      double& pending = groups_[g].pending_z[j];
      if (pending == 0.0) continue;
      into.push_back({j, static_cast<std::uint32_t>(g), static_cast<Scalar>(params_.alpha * pending)});
      pending = 0.0;
    }
  }

  /// Queues up to `budget` of group g's remaining folds.
  void take_background_folds(std::size_t g, std::size_t budget, std::vector<fold>& into) {
    group_state& group = groups_[g];
    while (group.pending_cursor < group.pending.size() && budget > 0) {
      const feature_index j = group.pending[group.pending_cursor++];
      double& pending = group.pending_z[j];
      if (pending == 0.0) continue;  // already folded with an active feature
      into.push_back({j, static_cast<std::uint32_t>(g), static_cast<Scalar>(params_.alpha * pending)});
      pending = 0.0;
      --budget;
    }
    if (group.pending_cursor == group.pending.size()) {
      group.pending.clear();
      group.pending_cursor = 0;
    }
  }

  /// Folds all of group g's unfinished old epoch into θ̃ now.
  void finish_pending(std::size_t g) {
    if (groups_[g].pending.empty()) return;
    urgent_.clear();
    take_background_folds(g, groups_[g].pending.size(), urgent_);
    for_each_range([&](std::size_t lo, std::size_t hi) {
      for (const fold& f : urgent_) apply_fold(f, lo, hi);
    });
  }

  /// A new epoch for the group: the current (z, D) become pending, z is multiplied by `factor` (B_t of the
  /// old epoch), entries below the trace floor are dropped, and B = 1, D = 0. An unfinished older epoch is
  /// folded first, all at once (the schedule in step_unchecked makes that rare).
  void start_epoch(std::size_t g, double factor) {
    group_state& group = groups_[g];
    finish_pending(g);
    auto d = segment(d_, group);
    const bool pending = (d.array() != Scalar(0)).any();
    if (pending) {
      group.pending_d = d;
      d.setZero();
    }
    std::size_t kept = 0;
    for (feature_index j : group.support) {
      if (pending) {
        group.pending_z[j] = group.z[j];
        group.pending.push_back(j);
      }
      const double z = group.z[j] * factor;
      if (std::abs(z) > params_.trace_floor) {
        group.z[j] = z;
        group.support[kept++] = j;
      } else {
        group.z[j] = 0.0;
      }
    }
    group.support.resize(kept);
    group.scale = 1.0;
  }

  void step_unchecked(const sparse_features& phi, const sparse_features& phi_next,
                      const Eigen::Ref<const vector>& cumulants) {
    for (std::size_t k = 0; k < size(); ++k) r_[static_cast<Eigen::Index>(k)] = cumulants[static_cast<Eigen::Index>(user_of_[k])];

    // Equation 4, e_t = γ_t λ e_{t−1} + φ_t, in the scaled form e = B z: scalars and n-sized arrays only.
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      group_state& group = groups_[g];
      const double scale = group.scale * group.gamma_t * group.spec.lambda;
      if (scale < params_.renormalise_below)
        start_epoch(g, scale);
      else
        group.scale = scale;
      const double increment = 1.0 / group.scale;
      for (feature_index j : phi) {
        if (group.z[j] == 0.0) group.support.push_back(j);
        group.z[j] += increment;
      }
      group.z_phi = z_sum(group, phi);
      group.z_next = z_sum(group, phi_next);
    }

    // Which old-epoch folds this step does: those of the features it reads anyway, in the order it reads
    // them, and enough of the rest that each old epoch is done before its group's next epoch ends.
    column_folds_.clear();
    background_folds_.clear();
    const std::size_t most_column_folds = (phi.active_count() + phi_next.active_count()) * groups_.size();
    if (column_folds_.capacity() < most_column_folds) column_folds_.reserve(most_column_folds);  // once per size
    for (feature_index j : phi) take_folds(j, column_folds_);
    for (feature_index j : phi_next)
      if (!phi.contains(j)) take_folds(j, column_folds_);
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      group_state& group = groups_[g];
      if (group.pending.empty()) continue;
      const std::size_t remaining = group.pending.size() - group.pending_cursor;
      const double beta = group.gamma_next * group.spec.lambda;  // the next decay, if γ stays
      const double steps_left =
          beta > 0.0 && beta < 1.0 ? std::floor(std::log(params_.renormalise_below / group.scale) / std::log(beta)) : 0.0;
      const std::size_t budget =
          steps_left >= 1.0 ? static_cast<std::size_t>(std::ceil(remaining / std::min(steps_left, 1e9))) : remaining;
      take_background_folds(g, budget, background_folds_);
    }

    for_each_range([&](std::size_t lo, std::size_t hi) { step_range(phi, phi_next, lo, hi); });

    for (std::size_t k = 0; k < size(); ++k) {
      const auto i = static_cast<Eigen::Index>(user_of_[k]);
      predictions_[i] = v_next_[static_cast<Eigen::Index>(k)];
      td_errors_[i] = delta_[static_cast<Eigen::Index>(k)];
    }
    for (group_state& group : groups_) group.gamma_t = group.gamma_next;
    ++steps_;
    if (params_.check_divergence && !(predictions_.allFinite() && td_errors_.allFinite() && d_.allFinite()))
      report_divergence();
  }

  /// Copies the learning state of `from`, a bank of the same configuration, into this bank's own buffers.
  /// No buffer is reallocated, so what points into them (the numpy views of the Python bindings) stays valid.
  void take_state(const learner_bank& from) {
    const auto copy_into = [](const auto& source, auto& target) {
      std::copy(source.data(), source.data() + source.size(), target.data());
    };
    steps_ = from.steps_;
    copy_into(from.theta_, theta_);
    copy_into(from.d_, d_);
    copy_into(from.predictions_, predictions_);
    copy_into(from.td_errors_, td_errors_);
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      const group_state& source = from.groups_[g];
      group_state& target = groups_[g];
      target.scale = source.scale;
      target.gamma_t = source.gamma_t;
      copy_into(source.z, target.z);
      target.support.assign(source.support.begin(), source.support.end());  // within the reserved n
      copy_into(source.pending_d, target.pending_d);
      copy_into(source.pending_z, target.pending_z);
      target.pending.assign(source.pending.begin(), source.pending.end());
      target.pending_cursor = source.pending_cursor;
    }
  }

  /// The configuration a state belongs to: n, the GVFs' groups, the groups and the parameters.
  void write_configuration(io::byte_writer& out) const {
    out.put<std::uint64_t>(sizeof(Scalar));
    out.put<std::uint64_t>(n_);
    out.put<std::uint64_t>(groups_.size());
    for (const group_state& g : groups_) {
      out.put(g.spec.lambda);
      out.put<std::uint8_t>(g.spec.constant_gamma.has_value());
      out.put(g.spec.constant_gamma.value_or(0.0));
    }
    std::vector<std::uint64_t> group_of(group_of_.begin(), group_of_.end());
    out.put_vector(group_of);
    out.put(params_.alpha);
    out.put(params_.renormalise_below);
    out.put(params_.trace_floor);
  }

  /// Names the first non-finite GVF: its prediction, TD error or D (the lazy trace's accumulated δ B).
  [[noreturn]] void report_divergence() const {
    for (std::size_t i = 0; i < size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i), slot = static_cast<Eigen::Index>(slot_of_[i]);
      if (std::isfinite(predictions_[k]) && std::isfinite(td_errors_[k]) && std::isfinite(d_[slot])) continue;
      std::ostringstream message;
      message << "learner_bank: GVF " << i << " diverged at step " << steps_ - 1 << ": prediction "
              << predictions_[k] << ", TD error " << td_errors_[k]
              << " (a step size too large for the cumulant's scale?); reset the bank or restore a checkpoint";
      throw divergence_error(message.str(), i, steps_ - 1);
    }
    throw divergence_error("learner_bank: a GVF diverged", 0, steps_ - 1);  // unreachable
  }

  /// The P-wide work of a step for internal slots [lo, hi).
  void step_range(const sparse_features& phi, const sparse_features& phi_next, std::size_t lo, std::size_t hi) {
    const auto first = static_cast<Eigen::Index>(lo), count = static_cast<Eigen::Index>(hi - lo);
    if (count <= 0) return;
    auto w = w_.segment(first, count), v = v_.segment(first, count), v_next = v_next_.segment(first, count);
    for (const group_state& group : groups_) {
      const auto [a, m] = overlap(group, lo, hi);
      if (m) w_.segment(a, m) = static_cast<Scalar>(params_.alpha / group.scale) * d_.segment(a, m);
    }
    v.setZero();
    v_next.setZero();
    // θ stays the same while z grows: θ̃ −= α D / B at φ_t. The same pass sums φ_tᵀθ̃ and, where φ_{t+1}
    // shares the feature, φ_{t+1}ᵀθ̃; a second pass reads the rest of φ_{t+1}.
    std::size_t next_fold = 0;
    const auto fold_column = [&](feature_index j) {
      while (next_fold < column_folds_.size() && column_folds_[next_fold].j == j) apply_fold(column_folds_[next_fold++], lo, hi);
    };
    for (feature_index j : phi) {
      fold_column(j);
      auto column = theta_.col(j).segment(first, count);
      column -= w;
      v += column;
      if (phi_next.contains(j)) v_next += column;
    }
    for (feature_index j : phi_next) {
      if (phi.contains(j)) continue;
      fold_column(j);
      v_next += theta_.col(j).segment(first, count);
    }
    for (const fold& f : background_folds_) apply_fold(f, lo, hi);

    // Equation 3: δ = r + γ_{t+1} φ_{t+1}ᵀθ − φ_tᵀθ, then θ += αδe, which is D += δ B.
    for (const group_state& group : groups_) {
      const auto [a, m] = overlap(group, lo, hi);
      if (m == 0) continue;
      auto d = d_.segment(a, m), delta = delta_.segment(a, m), gv = v_.segment(a, m), gv_next = v_next_.segment(a, m);
      gv += group.z_phi * d;
      gv_next += group.z_next * d;
      delta = r_.segment(a, m) + static_cast<Scalar>(group.gamma_next) * gv_next - gv;
      d += static_cast<Scalar>(group.scale) * delta;
      // v_{t+1} after the update: φ_{t+1}ᵀθ_{t+1} = φ_{t+1}ᵀθ_t + α δ B Σ_{j∈φ_{t+1}} z(j).
      gv_next += (static_cast<Scalar>(group.scale) * group.z_next) * delta;
    }
  }

  std::size_t n_;
  td_lambda params_;
  std::vector<group_state> groups_;
  std::vector<std::size_t> group_of_;  // user GVF → trace group
  std::vector<std::size_t> slot_of_;   // user GVF → internal slot
  std::vector<std::size_t> user_of_;   // internal slot → user GVF
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> theta_;  // θ̃, P×n, column j = feature j
  vector d_, w_, v_, v_next_, r_, delta_;  // internal order
  vector predictions_, td_errors_;         // user order
  std::vector<fold> column_folds_, background_folds_, urgent_;  // reused each step
  std::size_t threads_ = 1;
  std::uint64_t steps_ = 0;
};

}  // namespace nexting
