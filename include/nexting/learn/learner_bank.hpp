#pragma once
// P general value functions learned in parallel, held as a structure of arrays so that a step costs
// O(active features × P), not O(n × P). The learning rule is a policy: learner_bank<float> learns by
// TD(λ) (td_lambda.hpp), learner_bank<float, gtd_lambda> by GTD(λ), and so on for every header in
// nexting/learn/ that defines a learner.
//
// What the bank does for every learner: it checks the input, keeps the GVFs in the user's order at its
// edges and grouped by trace inside (bank_core.hpp), keeps the lazy traces and their folds, splits the
// P-wide work over threads, and saves and restores the state, as its bank_options say
// (bank_options.hpp: renormalisation, trace floor, change-following, fold epochs, rebases and the
// divergence check). What a learner defines:
//   - its hyperparameters, as the fields of its type (alpha, and any of its own), with validate() and
//     write_configuration();
//   - `trace`, the trace_kind that says how the trace takes in φ_t;
//   - `two_weight_vectors`, whether each GVF also has a second weight vector w (then secondary_step());
//   - `state<Scalar>`, the per-GVF values it carries from step to step (detail::no_learner_state if none);
//   - `step_range(core, state, φ_t, φ_{t+1}, lo, hi)`, the P-wide part of a step for slots [lo, hi): it
//     leaves δ in core.delta and φ_{t+1}ᵀθ_{t+1} in core.v_next; and `prepare` and `finish`, run before
//     and after it on the calling thread, and `before_traces`, before the traces take in φ_t.
//
// Off-policy, each step also takes ρ_t = π(a_t|s_t)/μ(a_t|s_t) of every trace group: the GVFs of a group
// share a target policy π, as they share γ and λ. ρ_t = 0 cuts the group's trace, which starts a new
// epoch of the lazy scheme. The forms without ρ take ρ ≡ 1 (on-policy).
//
// One step reads θ̃ once at each feature of φ_t ∪ φ_{t+1} and writes it at φ_t (TD(λ)); less traffic than
// a read pass over φ_{t+1} and an update pass over φ_t. With OpenMP (-fopenmp), set_threads(k) splits the
// P GVFs into k contiguous ranges, one per thread, for all the P-wide work.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/core/memory.hpp"
#include "nexting/core/threads.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/bank_core.hpp"
#include "nexting/learn/bank_options.hpp"
#include "nexting/learn/td_lambda.hpp"
#include "nexting/learn/trace_group.hpp"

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

template <class Scalar, class Learner = td_lambda>
class learner_bank {
  static_assert(std::is_floating_point_v<Scalar>, "learner_bank's Scalar must be float or double");

 public:
  using scalar_type = Scalar;
  using learner_type = Learner;
  using vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using parameters = Learner;

  /// P = group_of.size() GVFs over n = feature_dimension features; GVF i uses trace groups[group_of[i]].
  /// params are the learner's hyperparameters, options how the bank keeps its state and steps.
  learner_bank(std::size_t feature_dimension, std::vector<trace_group> groups, const std::vector<std::size_t>& group_of,
               Learner params, bank_options options = {})
      : n_(feature_dimension), params_(params), options_(resolved(options)) {
    params_.validate();
    require_step_sizes_fit(params_);
    detail::require(n_ > 0 && n_ <= sparse_features::max_dimension, "learner_bank: feature dimension must be in [1, ",
                    sparse_features::max_dimension, "], got ", n_);
    detail::require(!group_of.empty(), "learner_bank: there must be at least one GVF");
    detail::require(!groups.empty(), "learner_bank: there must be at least one trace group");
    for (const trace_group& group : groups) group.validate();
    for (std::size_t i = 0; i < group_of.size(); ++i)
      detail::require(group_of[i] < groups.size(), "learner_bank: GVF ", i, " names trace group ", group_of[i],
                      " but there are only ", groups.size());
    check_groups(params_, groups, 0);

    // Internal slots: the GVFs of group 0 first, then group 1, ..., each in user order.
    const std::size_t p = group_of.size();
    const std::size_t weight_bytes = detail::checked_bytes("learner_bank: the weights", sizeof(Scalar),
                                                           {p, n_, Learner::two_weight_vectors ? 2u : 1u});
    // each group's trace, pending folds and their flags, 18 bytes a feature, are written at once too
    const std::size_t trace_bytes = detail::checked_bytes("learner_bank: the traces", 18, {groups.size(), n_});
    detail::require_memory("learner_bank: its weights and traces",
                           weight_bytes > SIZE_MAX - trace_bytes ? SIZE_MAX : weight_bytes + trace_bytes);
    core_.n = n_;
    core_.renormalise_below = options_.renormalise_below;
    core_.trace_floor = options_.trace_floor;
    slot_of_.resize(p);
    user_of_.reserve(p);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      typename core::group_state state;
      state.spec = groups[g];
      state.alpha = params_.alpha;
      state.begin = user_of_.size();
      for (std::size_t i = 0; i < p; ++i)
        if (group_of[i] == g) {
          slot_of_[i] = user_of_.size();
          user_of_.push_back(i);
        }
      state.size = user_of_.size() - state.begin;
      state.z.assign(n_, 0.0);
      state.listed.assign(n_, 0);
      state.pending_z.assign(n_, 0.0);
      state.window_of.assign(n_, 0);
      state.support.reserve(n_);  // so that a step never grows them
      state.changes.reserve(n_);
      state.windows.resize(options_.fold_epochs);
      for (auto& w : state.windows) {
        w.h.setZero(static_cast<Eigen::Index>(state.size));
        w.members.reserve(n_);
      }
      core_.groups.push_back(std::move(state));
    }
    group_of_ = group_of;

    core_.theta.setZero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(n_));
    if constexpr (Learner::two_weight_vectors) {
      core_.secondary.setZero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(n_));
      core_.secondary_step = params_.secondary_step();
    }
    core_.background_folds.reserve(n_);
    core_.urgent.reserve(n_);
    for (vector* v : {&core_.d, &core_.keep, &core_.v, &core_.v_next, &core_.r, &core_.delta, &core_.offset_now,
                      &core_.pending_now, &core_.pending_phi, &predictions_, &td_errors_})
      v->setZero(p);
    if constexpr (Learner::two_weight_vectors) core_.offset_now_w.setZero(p);
    core_.active.resize(p, n_, Learner::two_weight_vectors);
    core_.active.enabled = Learner::changes_kernel && options_.follow_changes;
    core_.active.rebase_every = options_.rebase_every;
    core_.active.park_entering = Learner::park_entering;
    for (auto& group : core_.groups)  // (the α-bound needs the lazy trace's sums)
      group.eager = Learner::eager_cut_groups && core_.active.enabled && !params_.alpha_bound &&
                    group.spec.constant_gamma == 0.0;
    state_.resize(p, n_, core_.groups.size());
    reset();
  }

  /// All P GVFs share one trace group.
  learner_bank(std::size_t feature_dimension, std::size_t gvf_count, trace_group group, Learner params,
               bank_options options = {})
      : learner_bank(feature_dimension, {group}, std::vector<std::size_t>(gvf_count, 0), params, options) {}

  /// Zero weights and traces, as at construction.
  void reset() {
    core_.reset();
    for (auto& group : core_.groups) group.alpha = params_.alpha;
    state_.reset();
    predictions_.setZero();
    td_errors_.setZero();
    steps_ = 0;
  }

  /// One step for every GVF, from φ_t to φ_{t+1} with cumulants r_{t+1} (user order, size P), on-policy.
  /// Every trace group must have a constant γ; otherwise pass γ_{t+1} with the four-argument form.
  void step(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants) {
    for (std::size_t g = 0; g < group_count(); ++g)
      detail::require(core_.groups[g].spec.constant_gamma.has_value(), "learner_bank: trace group ", g,
                      " has a state-dependent gamma; pass gamma_{t+1} for every group to step()");
    check_step(phi, phi_next, cumulants);
    for (auto& group : core_.groups) {
      group.gamma_next = *group.spec.constant_gamma;
      group.rho = 1.0;
    }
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

  /// Off-policy: as above, with ρ_t = π(a_t|s_t)/μ(a_t|s_t) of every trace group's target policy π for the
  /// action a_t taken between φ_t and φ_{t+1} (size group_count(), each finite and ≥ 0).
  void step(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants,
            const Eigen::Ref<const vector>& next_gammas, const Eigen::Ref<const vector>& rhos) {
    check_step(phi, phi_next, cumulants);
    check_next_gammas(next_gammas);
    check_rhos(rhos);
    step_trusted(phi, phi_next, cumulants, next_gammas, rhos);
  }

  /// step() without its checks, for a caller that made its arguments itself and knows they fit: φ_t and
  /// φ_{t+1} of dimension n, P finite cumulants and one γ_{t+1} in [0, 1] per trace group, equal to the
  /// group's γ where that is constant. The pipeline checks its input once, at its edge, and then calls this.
  void step_trusted(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants,
                    const Eigen::Ref<const vector>& next_gammas) {
    for (std::size_t g = 0; g < group_count(); ++g) {
      core_.groups[g].gamma_next = static_cast<double>(next_gammas[static_cast<Eigen::Index>(g)]);
      core_.groups[g].rho = 1.0;
    }
    step_unchecked(phi, phi_next, cumulants);
  }
  /// As above, off-policy, with one finite ρ_t ≥ 0 per trace group.
  void step_trusted(const sparse_features& phi, const sparse_features& phi_next, const Eigen::Ref<const vector>& cumulants,
                    const Eigen::Ref<const vector>& next_gammas, const Eigen::Ref<const vector>& rhos) {
    for (std::size_t g = 0; g < group_count(); ++g) {
      core_.groups[g].gamma_next = static_cast<double>(next_gammas[static_cast<Eigen::Index>(g)]);
      core_.groups[g].rho = static_cast<double>(rhos[static_cast<Eigen::Index>(g)]);
    }
    step_unchecked(phi, phi_next, cumulants);
  }

  /// Throws, as step() would, unless next_gammas holds a valid γ_{t+1} for every trace group: one per
  /// group, each finite and in [0, 1], and equal to the group's γ where that is constant. (For callers
  /// that check a whole batch before its first step.)
  void check_next_gammas(const Eigen::Ref<const vector>& next_gammas) const {
    detail::require(static_cast<std::size_t>(next_gammas.size()) == group_count(), "learner_bank: got ",
                    next_gammas.size(), " values of gamma_{t+1}, expected one per trace group (", group_count(), ")");
    for (std::size_t g = 0; g < group_count(); ++g) {
      const double gamma = static_cast<double>(next_gammas[static_cast<Eigen::Index>(g)]);
      detail::require(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0, "learner_bank: gamma_{t+1} of trace group ",
                      g, " must be a finite number in [0, 1], got ", gamma);
      const auto& constant = core_.groups[g].spec.constant_gamma;
      detail::require(!constant || gamma == static_cast<double>(static_cast<Scalar>(*constant)),
                      "learner_bank: trace group ", g, " has constant gamma ", constant.value_or(0.0), " but got ", gamma);
    }
  }

  /// Throws, as step() would, unless rhos holds one finite ρ_t ≥ 0 per trace group.
  void check_rhos(const Eigen::Ref<const vector>& rhos) const {
    detail::require(static_cast<std::size_t>(rhos.size()) == group_count(), "learner_bank: got ", rhos.size(),
                    " values of rho_t, expected one per trace group (", group_count(), ")");
    for (std::size_t g = 0; g < group_count(); ++g) {
      const double rho = static_cast<double>(rhos[static_cast<Eigen::Index>(g)]);
      detail::require(std::isfinite(rho) && rho >= 0.0, "learner_bank: rho_t of trace group ", g,
                      " must be a finite number >= 0 (pi/mu of the action taken), got ", rho);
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
    std::size_t parked = 0;
    for (feature_index j : phi) {
      sums += core_.theta.col(j);
      parked += core_.active.parked[j];
    }
    if (parked) sums -= (static_cast<double>(parked) * core_.active.offset).template cast<Scalar>();
    for (const auto& group : core_.groups) {
      core_.segment(sums, group) += core_.segment(core_.d, group) * core::z_sum(group, phi);
      for (feature_index j : phi)
        if (group.pending_z[j] != 0.0)
          core_.segment(sums, group) +=
              static_cast<Scalar>(group.alpha * group.pending_z[j]) * group.windows[group.window_of[j]].h;
    }
    for (std::size_t k = 0; k < size(); ++k) out[static_cast<Eigen::Index>(user_of_[k])] = sums[static_cast<Eigen::Index>(k)];
  }
  vector predict(const sparse_features& phi) const {
    vector out(static_cast<Eigen::Index>(size()));
    predict(phi, out);
    return out;
  }

  /// θ^i, the n weights of GVF i.
  vector weights(std::size_t i) const { return true_weights(core_.theta, i, core_.groups[group_of(i)].alpha); }

  /// w^i, the second weight vector of GVF i (of a gradient-TD learner).
  template <class L = Learner, std::enable_if_t<L::two_weight_vectors, int> = 0>
  vector secondary_weights(std::size_t i) const {
    return true_weights(core_.secondary, i, core_.secondary_step);
  }

  /// Folds the lazy parts of every trace into the stored state: afterwards stored_weights() holds θ
  /// exactly (column j: feature j's weights, rows in storage order, see storage_slot) and trace(g) holds
  /// e exactly, until the next step. The learning itself is unchanged (this is the renormalisation a step
  /// does when B_t gets small, done now and for every group). Costs O(trace support × P), like a dense step.
  void synchronise() {
    core_.unpark_all();
    for (std::size_t g = 0; g < group_count(); ++g) {
      core_.start_epoch(g, core_.groups[g].scale);
      core_.finish_pending(g);
    }
  }

  /// θ̃, the stored P×n weights: column j holds feature j, row storage_slot(i) holds GVF i. The true
  /// weights are θ̃ plus the lazy trace terms (see bank_core.hpp): equal to θ̃ after synchronise(). The
  /// change-following step keeps the columns of features active on consecutive steps offset by a running
  /// vector (active_columns.hpp), so read these after synchronise().
  const matrix& stored_weights() const noexcept { return core_.theta; }
  /// For writing: it first takes every column out of that offset, so that adding Δ to an entry adds Δ to
  /// that weight; predictions() are updated by the next step. A write after later steps needs this call
  /// again (keep no reference across steps).
  matrix& stored_weights() {
    core_.unpark_all();
    return core_.theta;
  }
  /// The row of stored_weights() that holds GVF i (GVFs are stored grouped by trace).
  std::size_t storage_slot(std::size_t i) const { return slot_of_[checked_gvf(i)]; }
  /// The stored trace z of group g (n values): the trace is e = trace_scale(g) × z, and z = e after
  /// synchronise().
  const std::vector<double>& trace(std::size_t g) const { return core_.groups[checked_group(g)].z; }
  double trace_scale(std::size_t g) const { return core_.groups[checked_group(g)].scale; }

  /// Everything a step depends on, as bytes: the configuration (to check on restore), the stored weights,
  /// the lazy traces with their scales and unfinished folds, the learner's own state and the step counter.
  /// Restoring it into a bank of the same configuration continues bit for bit as this bank would.
  /// (Threads are not saved.)
  std::string save_state() const {
    io::byte_writer out;
    save_state(out);
    return std::move(out.bytes());
  }
  /// The same, appended to `out` (reserved up front: growing a string of gigabytes by doubling would
  /// hold the old and the new buffer at once; capacity not yet written costs no memory).
  void save_state(io::byte_writer& out) const {
    std::size_t expected = static_cast<std::size_t>(core_.theta.size() + core_.d.size() + predictions_.size() +
                                                    td_errors_.size() + core_.secondary.size()) * sizeof(Scalar);
    for (const auto& g : core_.groups) expected += (g.z.size() + g.support.size()) * sizeof(double) + 4096;
    out.bytes().reserve(out.bytes().size() + expected + expected / 2 + (1 << 20));
    io::byte_writer configuration;
    write_configuration(configuration);
    out.put_string(configuration.bytes());
    out.put<std::uint64_t>(steps_);
    out.put_array(core_.theta.data(), static_cast<std::size_t>(core_.theta.size()));
    for (const vector* v : {&core_.d, &predictions_, &td_errors_})
      out.put_array(v->data(), static_cast<std::size_t>(v->size()));
    for (const auto& g : core_.groups) {
      out.put(g.scale);
      out.put(g.gamma_t);
      out.put_vector(g.z);
      out.put_vector(g.support);
      core_.save_windows(out, g);
    }
    if constexpr (Learner::two_weight_vectors)
      out.put_array(core_.secondary.data(), static_cast<std::size_t>(core_.secondary.size()));
    if (params_.alpha_bound)
      for (const auto& g : core_.groups) out.put(g.alpha);
    for (const auto& g : core_.groups) out.put(g.common);
    core_.active.save(out);
    state_.save(out, core_);
  }

  /// Restores a save_state() of a bank with the same features, GVFs, trace groups, learner and parameters.
  /// Throws invalid_input, leaving this bank unchanged, if the bytes are truncated, inconsistent or come
  /// from a bank of another configuration.
  void restore_state(std::string_view bytes) {
    io::byte_reader in(bytes, "learner_bank state");
    io::byte_writer mine;
    write_configuration(mine);
    const std::string theirs = in.get_string(bytes.size(), "the configuration");  // any length: then compared
    detail::require(theirs == mine.bytes(), "learner_bank state: it was saved by a bank with other features, GVFs, "
                                           "trace groups, learner or parameters");
    learner_bank copy(*this);  // filled, then swapped in: on error this bank is untouched
    copy.steps_ = in.get<std::uint64_t>("the step counter");
    in.get_array(copy.core_.theta.data(), static_cast<std::size_t>(copy.core_.theta.size()), "the weights");
    for (vector* v : {&copy.core_.d, &copy.predictions_, &copy.td_errors_})
      in.get_array(v->data(), static_cast<std::size_t>(v->size()), "a per-GVF vector");
    for (auto& g : copy.core_.groups) {
      g.scale = in.get<double>("a trace scale");
      g.gamma_t = in.get<double>("a trace's gamma_t");
      detail::require(std::isfinite(g.scale) && g.scale > 0.0 && g.scale <= 1.0 && g.gamma_t >= 0.0 && g.gamma_t <= 1.0,
                      "learner_bank state: a trace scale or gamma is out of range");
      in.get_array(g.z.data(), n_, "a trace");
      for (feature_index j : g.support) g.listed[j] = 0;
      g.support = in.get_vector<feature_index>(n_, "a trace's support");
      copy.core_.restore_windows(in, g);
      g.z_squares = 0.0;
      for (feature_index j : g.support) {
        detail::require(j < n_, "learner_bank state: a trace index is out of range");
        detail::require(!g.listed[j], "learner_bank state: feature ", j, " is listed twice in a trace's support");
        g.listed[j] = 1;
        g.z_squares += g.z[j] * g.z[j];
      }
      for (std::size_t j = 0; j < n_; ++j)  // a trace is finite, and zero outside its support
        detail::require(std::isfinite(g.z[j]) && (g.listed[j] || g.z[j] == 0.0), "learner_bank state: trace entry ", j,
                        " is ", g.z[j], (g.listed[j] ? "" : " outside the trace's support"), " (a corrupted state?)");
      g.support.reserve(n_);
    }
    if constexpr (Learner::two_weight_vectors)
      in.get_array(copy.core_.secondary.data(), static_cast<std::size_t>(copy.core_.secondary.size()),
                   "the second weights");
    if (params_.alpha_bound)
      for (auto& g : copy.core_.groups) {
        g.alpha = in.get<double>("a trace group's step size");
        detail::require(std::isfinite(g.alpha) && g.alpha > 0.0 && g.alpha <= params_.alpha,
                        "learner_bank state: a step size is out of range");
      }
    for (auto& g : copy.core_.groups) {
      g.common = in.get<double>("a trace's common value");
      detail::require(std::isfinite(g.common), "learner_bank state: a trace's common value is not finite");
    }
    copy.core_.active.restore(in, n_);
    copy.state_.restore(in, copy.core_);
    in.finish();
    // A corrupted state can hold NaN or Inf where a step never leaves one: refused, as set_weights refuses them.
    const auto finite = [](const auto& values, const char* what) {
      detail::require(values.allFinite(), "learner_bank state: ", what, " are not all finite (a corrupted state?)");
    };
    finite(copy.core_.theta, "the weights");
    finite(copy.core_.secondary, "the second weights");
    finite(copy.core_.d, "the traces' accumulated TD errors (D)");
    finite(copy.predictions_, "the predictions");
    finite(copy.td_errors_, "the TD errors");

    if (!copy.core_.active.enabled) copy.core_.unpark_all();  // saved by a bank that follows changes
    // Saved by a bank that kept a γ = 0 group's trace lazily (one without the change-following step, say):
    // its lazy part is folded in, as synchronise() does, before this bank updates the group eagerly.
    for (const auto& g : copy.core_.groups)
      if (g.eager && (g.live > 0 || (copy.core_.segment(copy.core_.d, g).array() != Scalar(0)).any())) {
        copy.synchronise();
        break;
      }
    take_state(copy);
  }

  /// Checks, before a bank of this configuration is made, what restore_state(state) checks first: that the
  /// state was saved by a bank of this configuration, and that it is long enough to hold the weights and
  /// traces such a bank allocates. Throws invalid_input otherwise. For a configuration and a state that
  /// come together from outside (an unpickled bank): a forged one of 2^27 features and a few kilobytes of
  /// state is refused before it allocates gigabytes.
  static void check_state_fits(std::string_view state, std::size_t feature_dimension,
                               const std::vector<trace_group>& groups, const std::vector<std::size_t>& group_of,
                               const Learner& params, bank_options options = {}) {
    params.validate();
    options = resolved(options);
    io::byte_writer mine;
    write_configuration(mine, feature_dimension, groups, group_of, params, options);
    io::byte_reader in(state, "learner_bank state");
    const std::string_view theirs = in.get_view(state.size(), "the configuration");
    detail::require(theirs == mine.bytes(), "learner_bank state: it was saved by a bank with other features, GVFs, "
                                           "trace groups, learner or parameters");
    // the weights (one Scalar a GVF and feature, two with w) and each group's trace (a double a feature)
    const long double weights = static_cast<long double>(group_of.size()) * feature_dimension * sizeof(Scalar) *
                                (Learner::two_weight_vectors ? 2 : 1);
    const long double traces = static_cast<long double>(groups.size()) * feature_dimension * sizeof(double);
    detail::require(static_cast<long double>(in.remaining()) >= weights + traces, "learner_bank state: ",
                    in.remaining(), " bytes after the configuration cannot hold the weights and traces of ",
                    group_of.size(), " GVFs over ", feature_dimension, " features (a truncated or forged state?)");
  }

  /// Threads for the P-wide work of each step. More than 1 needs a build with OpenMP (-fopenmp).
  void set_threads(std::size_t threads) {
    detail::require_threads(threads, "learner_bank");
    core_.threads = threads;
  }
  std::size_t threads() const noexcept { return core_.threads; }
  /// How many GVFs a thread takes through a whole step before the next ones (default 4096): the step's
  /// per-GVF vectors of a block stay in cache while it visits the weight columns. The results do not
  /// depend on it. A multiple of 16, at least 16.
  void set_block_slots(std::size_t slots) {
    detail::require(slots >= 16 && slots % 16 == 0, "learner_bank: block_slots must be a multiple of 16, at least 16, got ",
                    slots);
    core_.block_slots = slots;
  }
  std::size_t block_slots() const noexcept { return core_.block_slots; }
  /// The most threads set_threads accepts: 256 with OpenMP, 1 without.
  static std::size_t max_threads() { return detail::max_threads(); }

  /// P, the number of GVFs.
  std::size_t size() const noexcept { return user_of_.size(); }
  /// n, the number of features.
  std::size_t feature_dimension() const noexcept { return n_; }
  std::size_t group_count() const noexcept { return core_.groups.size(); }
  const trace_group& group(std::size_t g) const { return core_.groups[checked_group(g)].spec; }
  /// The trace group of GVF i.
  std::size_t group_of(std::size_t i) const { return group_of_[checked_gvf(i)]; }
  const Learner& params() const noexcept { return params_; }
  /// The bank's options, with renormalise_below resolved (never 0).
  const bank_options& options() const noexcept { return options_; }
  /// The step size α of trace group g's GVFs now: params().alpha, or less under the α-bound.
  double step_size(std::size_t g) const { return core_.groups[checked_group(g)].alpha; }
  /// Steps since construction or reset.
  std::uint64_t steps() const noexcept { return steps_; }
  /// Features whose weight columns the change-following step keeps parked (active_columns.hpp): those of
  /// the last step's φ_{t+1} (of φ_t ∩ φ_{t+1} where most features changed), which the next step does not
  /// touch unless they leave. 0 with follow_changes off.
  std::size_t parked_features() const noexcept { return core_.active.members.size(); }

  /// What the last step wrote, for understanding its cost: the weight columns it visited, and the folds
  /// of ended epochs (bank_core.hpp) it did in those visits and in the background. A fold touches one
  /// trace group's slice of a column.
  struct step_work {
    std::size_t visited_columns = 0, visit_folds = 0, background_folds = 0;
  };
  step_work last_step_work() const noexcept {
    step_work work;
    const active_columns& plan = core_.active;
    work.visited_columns = plan.enabled ? plan.stale.size() + plan.parked_visits.size() + plan.direct_visits.size() +
                                              plan.entering.size()
                                        : core_.full_pass_columns;
    work.visit_folds = core_.column_folds.size();
    work.background_folds = core_.background_folds.size();
    return work;
  }
  /// Features on which trace group g's trace is currently nonzero.
  std::size_t trace_support(std::size_t g) const { return core_.groups[checked_group(g)].support.size(); }

 private:
  using core = detail::bank_core<Scalar>;
  using learner_state = typename Learner::template state<Scalar>;

  /// A learner may refuse some trace groups (TDC has no λ); by default it takes any. (The int/long
  /// argument prefers the first overload where the learner has check_groups.)
  template <class L>
  static auto check_groups(const L& params, const std::vector<trace_group>& groups, int)
      -> decltype(params.check_groups(groups)) {
    return params.check_groups(groups);
  }
  template <class L>
  static void check_groups(const L&, const std::vector<trace_group>&, long) {}

  /// The true weights of GVF i in `stored` (θ̃ or w̃) with that matrix's step size.
  vector true_weights(const matrix& stored, std::size_t i, double step_size) const {
    const std::size_t k = slot_of_[checked_gvf(i)];
    const auto& group = core_.groups[group_of_[i]];
    vector weights = stored.row(static_cast<Eigen::Index>(k)).transpose();
    const double d = static_cast<double>(core_.d[static_cast<Eigen::Index>(k)]);
    const auto& offset = &stored == &core_.theta ? core_.active.offset : core_.active.offset_w;
    for (feature_index j : core_.active.members)
      weights[j] = static_cast<Scalar>(weights[j] - offset[static_cast<Eigen::Index>(k)]);
    for (feature_index j : group.support) weights[j] += static_cast<Scalar>(step_size * group.z[j] * d);
    for (std::size_t age = 0; age < group.live; ++age) {
      const std::size_t slot = core::slot(group, age);
      const auto& window = group.windows[slot];
      const double h = static_cast<double>(window.h[static_cast<Eigen::Index>(k - group.begin)]);
      for (feature_index j : window.members)
        if (group.pending_z[j] != 0.0 && group.window_of[j] == slot)
          weights[j] += static_cast<Scalar>(step_size * group.pending_z[j] * h);
    }
    return weights;
  }

  std::size_t checked_gvf(std::size_t i) const {
    detail::require(i < size(), "learner_bank: GVF index ", i, " is out of range for ", size(), " GVFs");
    return i;
  }
  std::size_t checked_group(std::size_t g) const {
    detail::require(g < group_count(), "learner_bank: trace group ", g, " is out of range for ", group_count(),
                    " trace groups");
    return g;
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
    // First whether all are finite, without a branch per value (x − x is 0 for a finite x, NaN otherwise),
    // then, only if not, which one is not.
    int finite = 1;
    const Scalar* values = cumulants.data();
    for (Eigen::Index i = 0; i < cumulants.size(); ++i) finite &= values[i] - values[i] == Scalar(0);
    if (finite) return;
    for (Eigen::Index i = 0; i < cumulants.size(); ++i)
      detail::require(std::isfinite(cumulants[i]), "learner_bank: the cumulant of GVF ", i, " is not finite (",
                      cumulants[i], ")");
  }

  void step_unchecked(const sparse_features& phi, const sparse_features& phi_next,
                      const Eigen::Ref<const vector>& cumulants) {
    for (std::size_t k = 0; k < size(); ++k)
      core_.r[static_cast<Eigen::Index>(k)] = cumulants[static_cast<Eigen::Index>(user_of_[k])];
    params_.before_traces(core_, state_);
    core_.update_traces(Learner::trace, phi, phi_next);  // scalars and n-sized arrays only
    if (params_.alpha_bound) core_.bound_step_sizes();
    core_.schedule_folds(phi, phi_next);
    Learner::prepare(core_, state_, phi, phi_next);
    core_.for_each_range(
        [&](std::size_t lo, std::size_t hi) { Learner::step_range(core_, state_, phi, phi_next, lo, hi); });
    Learner::finish(core_, state_, phi, phi_next);
    if (core_.active.enabled) core_.active.advance();

    // Back to the user's order; then whether every prediction, TD error and D is finite, in a pass of its
    // own without branches (a finite x has x − x = 0, an infinite or NaN one NaN): cheaper than three
    // std::isfinite in the scattering loop.
    for (std::size_t k = 0; k < size(); ++k) {
      const auto i = static_cast<Eigen::Index>(user_of_[k]), slot = static_cast<Eigen::Index>(k);
      predictions_[i] = core_.v_next[slot];
      td_errors_[i] = core_.delta[slot];
    }
    int finite = 1;
    const Scalar *prediction = core_.v_next.data(), *td_error = core_.delta.data(), *d = core_.d.data();
    for (std::size_t k = 0; k < size(); ++k)
      finite &= (prediction[k] - prediction[k]) + (td_error[k] - td_error[k]) + (d[k] - d[k]) == Scalar(0);
    for (auto& group : core_.groups) group.gamma_t = group.gamma_next;
    ++steps_;
    if (options_.check_divergence && !(finite && state_.all_finite())) report_divergence();
  }

  /// Copies the learning state of `from`, a bank of the same configuration, into this bank's own buffers.
  /// No buffer is reallocated, so what points into them (the numpy views of the Python bindings) stays valid.
  void take_state(const learner_bank& from) {
    const auto copy_into = [](const auto& source, auto& target) {
      std::copy(source.data(), source.data() + source.size(), target.data());
    };
    steps_ = from.steps_;
    copy_into(from.core_.theta, core_.theta);
    copy_into(from.core_.secondary, core_.secondary);
    copy_into(from.core_.d, core_.d);
    copy_into(from.predictions_, predictions_);
    copy_into(from.td_errors_, td_errors_);
    for (std::size_t g = 0; g < group_count(); ++g) {
      const auto& source = from.core_.groups[g];
      auto& target = core_.groups[g];
      target.alpha = source.alpha;
      target.scale = source.scale;
      target.gamma_t = source.gamma_t;
      target.z_squares = source.z_squares;
      target.trace_dot_phi = source.trace_dot_phi;
      target.trace_norm2 = source.trace_norm2;
      target.common = source.common;
      copy_into(source.z, target.z);
      copy_into(source.listed, target.listed);
      target.support.assign(source.support.begin(), source.support.end());  // within the reserved n
      copy_into(source.pending_z, target.pending_z);
      copy_into(source.window_of, target.window_of);
      target.oldest = source.oldest;
      target.live = source.live;
      for (std::size_t slot = 0; slot < source.windows.size(); ++slot) {
        const auto& from_window = source.windows[slot];
        auto& to_window = target.windows[slot];
        copy_into(from_window.h, to_window.h);
        to_window.g = from_window.g;
        to_window.members.assign(from_window.members.begin(), from_window.members.end());  // within n
        to_window.cursor = from_window.cursor;
        to_window.parked_pending = from_window.parked_pending;
        to_window.parked_pending_now = from_window.parked_pending_now;
      }
    }
    core_.active.assign(from.core_.active);
    state_ = from.state_;
  }

  /// The options, checked, with renormalise_below's default for Scalar where it is 0.
  static bank_options resolved(bank_options options) {
    options.validate("learner_bank");
    if (options.renormalise_below == 0.0) options.renormalise_below = default_renormalise_below<Scalar>();
    return options;
  }

  /// α (and β) as Scalar: 1e39 is finite as a double but inf as a float, and the first step would diverge.
  static void require_step_sizes_fit(const Learner& params) {
    const char* type = sizeof(Scalar) == 4 ? "float32" : "float64";
    constexpr auto largest = static_cast<double>(std::numeric_limits<Scalar>::max());
    detail::require(params.alpha <= largest, "learner_bank: alpha ", params.alpha, " is too large for a ", type, " bank");
    if constexpr (Learner::two_weight_vectors)
      detail::require(params.beta <= largest, "learner_bank: beta ", params.beta, " is too large for a ", type, " bank");
  }

  /// The configuration a state belongs to: n, the GVFs' groups, the groups and the learner's parameters.
  void write_configuration(io::byte_writer& out) const {
    std::vector<trace_group> groups;
    for (const auto& g : core_.groups) groups.push_back(g.spec);
    write_configuration(out, n_, groups, group_of_, params_, options_);
  }
  /// The same for a bank not made yet (params as the bank keeps them: renormalise_below never 0).
  static void write_configuration(io::byte_writer& out, std::size_t n, const std::vector<trace_group>& groups,
                                  const std::vector<std::size_t>& gvf_groups, const Learner& params,
                                  const bank_options& options) {
    out.put<std::uint64_t>(sizeof(Scalar));
    out.put<std::uint64_t>(n);
    out.put<std::uint64_t>(groups.size());
    for (const auto& g : groups) {
      out.put(g.lambda);
      out.put<std::uint8_t>(g.constant_gamma.has_value());
      out.put(g.constant_gamma.value_or(0.0));
    }
    std::vector<std::uint64_t> group_of(gvf_groups.begin(), gvf_groups.end());
    out.put_vector(group_of);
    params.write_configuration(out, options);
  }

  /// Names the first non-finite GVF: its prediction, TD error or D (the lazy trace's accumulated δ B).
  [[noreturn]] void report_divergence() const {
    for (std::size_t i = 0; i < size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i), slot = static_cast<Eigen::Index>(slot_of_[i]);
      if (std::isfinite(predictions_[k]) && std::isfinite(td_errors_[k]) && std::isfinite(core_.d[slot]) &&
          state_.all_finite(static_cast<std::size_t>(slot)))
        continue;
      std::ostringstream message;
      message << "learner_bank: GVF " << i << " diverged at step " << steps_ - 1 << ": prediction "
              << predictions_[k] << ", TD error " << td_errors_[k]
              << " (a step size too large for the cumulant's scale?); reset the bank or restore a checkpoint";
      throw divergence_error(message.str(), i, steps_ - 1);
    }
    throw divergence_error("learner_bank: a GVF diverged", 0, steps_ - 1);  // unreachable
  }

  std::size_t n_;
  Learner params_;
  bank_options options_;
  core core_;
  learner_state state_;
  std::vector<std::size_t> group_of_;  // user GVF → trace group
  std::vector<std::size_t> slot_of_;   // user GVF → internal slot
  std::vector<std::size_t> user_of_;   // internal slot → user GVF
  vector predictions_, td_errors_;     // user order
  std::uint64_t steps_ = 0;
};

}  // namespace nexting
