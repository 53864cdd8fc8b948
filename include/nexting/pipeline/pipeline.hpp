#pragma once
// The composed Horde: a tile coder, a set of GVF questions and the learner that answers them, owned
// together, with the feature vectors and signals that pass between them. Each step is the paper's
// loop (section 3):
//
//   x_{t+1} ──coder──▶ φ_{t+1}, x_{t+1} scaled to [0, 1]
//   (x_{t+1}, scaled, φ_{t+1}) ──questions──▶ cumulants r_{t+1}, γ_{t+1} of every trace
//   (φ_t, φ_{t+1}, r_{t+1}, γ_{t+1}) ──learner──▶ predictions v_{t+1} = φ_{t+1}ᵀθ_{t+1} of every GVF
//
// e.g.
//
//   auto p = nexting::make_pipeline<float>(coder, questions, nexting::td_lambda{0.1 / coder.active_count()});
//   p.start(x0);
//   while (next(x)) { p.step(x); use(p.predictions()); }
//
// The observation is checked once, here (its size, and every reading finite); the coder, the
// questions and the learner then run their unchecked paths, and only what can go wrong per step (a
// cumulant or γ-function's value) is checked again. The coder tiles the first coder.input_count()
// readings; the questions see all of them, so a row may carry signals that are predicted but not tiled.
// The learner is made by the pipeline from the questions' traces, or adopted once checked to fit them;
// with Learner a reference (learner_bank<float>&), the pipeline steps a learner it borrows and never
// moves, so that the learner stays where its owner keeps it.
// For features computed elsewhere, start(x, φ) and step(x, φ) skip the coder (features_given, below, is
// the coder of a pipeline that has none).

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/gvf/observation.hpp"
#include "nexting/gvf/policy.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/learner_bank.hpp"

namespace nexting {

namespace detail {
template <class T, class = void>
struct has_write_configuration : std::false_type {};
template <class T>
struct has_write_configuration<T, std::void_t<decltype(std::declval<const T&>().write_configuration(
                                      std::declval<io::byte_writer&>()))>> : std::true_type {};

template <class Questions, class = void>
struct has_off_policy : std::false_type {};
template <class Questions>
struct has_off_policy<Questions, std::void_t<decltype(std::declval<const Questions&>().off_policy())>> : std::true_type {};
}  // namespace detail

template <class Coder, class Questions, class Learner>
class pipeline {
  using learner_value = std::remove_reference_t<Learner>;  // the learner's type, owned or borrowed

 public:
  using coder_type = Coder;
  using questions_type = Questions;
  using learner_type = learner_value;
  using scalar_type = typename learner_value::scalar_type;
  using vector = typename learner_value::vector;

  /// Checks that the parts fit (the questions' features are the coder's, and the questions see at least
  /// the coder's inputs), then makes the learner for the questions with these parameters and bank options.
  pipeline(Coder coder, Questions questions, typename learner_value::parameters params, bank_options options = {})
      : coder_(std::move(coder)),
        questions_(std::move(questions)),
        learner_(make_learner(coder_, questions_, params, options)) {
    size_buffers();
  }

  /// Adopts a learner made elsewhere (a caller's bank, with its learned state) once it is checked to fit
  /// the questions (their features, GVFs and trace groups); if it does not, invalid_input names the first
  /// difference and the learner is not moved. take_learner() gives it back. With Learner a reference, the
  /// pipeline borrows the caller's learner instead, which must outlive it.
  pipeline(Coder coder, Questions questions, Learner&& learner)
      : coder_(std::move(coder)), questions_(std::move(questions)), learner_(checked(coder_, questions_, learner)) {
    size_buffers();
  }

  /// The learner, moved out: the pipeline is not to be stepped again.
  Learner take_learner() && { return std::move(learner_); }

  /// Encodes the first observation x_0 (questions().sensor_count() readings): φ_0 for the first step.
  /// Throws invalid_input, naming the reading, if x_0 has the wrong size or a non-finite value; nothing
  /// changes then. Calling it again starts a new episode of observations with the learned weights.
  void start(const Eigen::Ref<const Eigen::VectorXd>& x0) {
    check_observation(x0, "x_0");
    encode(x0, phi_, scaled_);
    coder_.count_last_clamps();
    x_ = x0;
    started_ = true;
  }

  /// One step of every GVF from the current observation to x_{t+1}. Throws invalid_input, leaving the
  /// pipeline unchanged, if x_{t+1} has the wrong size or a non-finite reading, or a question's cumulant
  /// or γ is invalid there. Throws divergence_error, as the learner does, after a step that made a
  /// prediction non-finite: reset() or restore_state() then.
  void step(const Eigen::Ref<const Eigen::VectorXd>& x_next) {
    require(started_, "pipeline: call start(x_0) with the first observation before step()");
    require(!off_policy(), "pipeline: the questions have target policies; pass the action the behaviour took, "
            "step(x, behaviour_action{a, mu})");
    check_observation(x_next, "x_{t+1}");
    encode(x_next, phi_next_, scaled_next_);
    learn(x_next, true, false);
  }

  /// Off-policy: the step of the action a_t that the behaviour took at the current observation, with its
  /// probability μ(a_t|s_t). Each trace group learns with ρ_t = π(a_t|s_t)/μ(a_t|s_t) of its target policy,
  /// evaluated at the current observation (1 for the on-policy questions). Throws as step(x) does, and
  /// for a μ outside (0, 1] or a target policy's probability outside [0, 1].
  void step(const Eigen::Ref<const Eigen::VectorXd>& x_next, const behaviour_action& taken) {
    require(started_, "pipeline: call start(x_0) with the first observation before step()");
    check_observation(x_next, "x_{t+1}");
    questions_.evaluate_rhos(observation{x_, scaled_, phi_}, taken, rhos_next_);
    encode(x_next, phi_next_, scaled_next_);
    learn(x_next, true, true);
  }

  /// Off-policy, with ρ_t of every trace group already computed: for a caller that knows π(a_t|s_t) only
  /// as a number, not as a function of the observation (Python's Pipeline, a policy learned elsewhere).
  /// The questions' own target policies are not evaluated. Throws as step(x) does, and for a ρ that is
  /// not finite or below 0, or not one per trace group.
  void step_with_rhos(const Eigen::Ref<const Eigen::VectorXd>& x_next, const Eigen::Ref<const vector>& rhos) {
    require(started_, "pipeline: call start(x_0) with the first observation before step()");
    check_observation(x_next, "x_{t+1}");
    learner_.check_rhos(rhos);
    rhos_next_ = rhos;
    encode(x_next, phi_next_, scaled_next_);
    learn(x_next, true, true);
  }

  /// start and step for features computed elsewhere (another feature constructor, a batch encoded
  /// before): φ is checked for its dimension and x as above. The coder is not used, so no clamps are
  /// counted, and the questions see the readings as given as their scaled form too.
  void start(const Eigen::Ref<const Eigen::VectorXd>& x0, const sparse_features& phi0) {
    check_observation(x0, "x_0");
    check_features(phi0, "phi_0");
    phi_ = phi0;
    scaled_ = x0;
    x_ = x0;
    started_ = true;
  }
  void step(const Eigen::Ref<const Eigen::VectorXd>& x_next, const sparse_features& phi_next) {
    require(started_, "pipeline: call start(x_0) with the first observation before step()");
    require(!off_policy(), "pipeline: the questions have target policies; their steps need the action taken");
    check_observation(x_next, "x_{t+1}");
    check_features(phi_next, "phi_{t+1}");
    phi_next_ = phi_next;
    scaled_next_ = x_next;
    learn(x_next, false, false);
  }
  /// Off-policy, with features computed elsewhere: as step(x, taken), with φ_{t+1} given.
  void step(const Eigen::Ref<const Eigen::VectorXd>& x_next, const sparse_features& phi_next,
            const behaviour_action& taken) {
    require(started_, "pipeline: call start(x_0) with the first observation before step()");
    check_observation(x_next, "x_{t+1}");
    check_features(phi_next, "phi_{t+1}");
    questions_.evaluate_rhos(observation{x_, scaled_, phi_}, taken, rhos_next_);
    phi_next_ = phi_next;
    scaled_next_ = x_next;
    learn(x_next, false, true);
  }

  /// Zero weights and traces, and no current observation: start() comes next.
  void reset() {
    learner_.reset();
    started_ = false;
  }

  /// v_{t+1} of every GVF after the last step (the learner's order, which is the questions').
  const vector& predictions() const noexcept { return learner_.predictions(); }
  /// φ of the current observation (φ_{t+1} of the last step).
  const sparse_features& features() const noexcept { return phi_; }
  /// φ_t of the last step (until the next step() call, which reuses its buffer, even when it throws).
  const sparse_features& previous_features() const noexcept { return phi_next_; }
  /// The current observation's readings as the coder scaled them to [0, 1] (NaN past the coder's inputs).
  const Eigen::VectorXd& scaled() const noexcept { return scaled_; }
  /// r_{t+1} of every GVF and γ_{t+1} of every trace group, as the last step learned from them.
  const vector& cumulants() const noexcept { return cumulants_; }
  const vector& next_gammas() const noexcept { return next_gammas_; }
  /// ρ_t of every trace group in the last off-policy step.
  const vector& rhos() const noexcept { return rhos_; }
  /// True after start().
  bool started() const noexcept { return started_; }
  /// Whether some question has a target policy, so that a step needs the behaviour's action.
  bool off_policy() const {
    if constexpr (detail::has_off_policy<Questions>::value)
      return questions_.off_policy();
    else
      return false;
  }
  /// Steps learned since construction or reset.
  std::uint64_t steps() const noexcept { return learner_.steps(); }

  const Coder& coder() const noexcept { return coder_; }
  const Questions& questions() const noexcept { return questions_; }
  const learner_value& learner() const noexcept { return learner_; }
  /// For what the pipeline does not wrap (threads, stored weights). reset() the pipeline, not the learner.
  learner_value& learner() noexcept { return learner_; }

  /// Everything the next step depends on, as bytes: the learner's state, the current observation's φ and
  /// scaled readings (and, off-policy, its raw readings, for the target policies), and the coder's clamp
  /// counts. restore_state continues bit for bit from it.
  std::string save_state() const {
    io::byte_writer out;
    out.put_string(coder_configuration());
    out.put_string(questions_configuration());
    out.put_nested([&](io::byte_writer& nested) { learner_.save_state(nested); });  // as put_string, not copied
    out.put<std::uint8_t>(started_);
    std::vector<feature_index> active(phi_.begin(), phi_.end());
    out.put_vector(active);
    out.put_array(scaled_.data(), static_cast<std::size_t>(scaled_.size()));
    out.put_vector(coder_.clamp_counts());
    if (off_policy()) out.put_array(x_.data(), static_cast<std::size_t>(x_.size()));
    return std::move(out.bytes());
  }

  /// Restores a save_state() of a pipeline with the same parts. Throws invalid_input, leaving this
  /// pipeline unchanged, if the bytes are truncated, inconsistent or from another configuration.
  void restore_state(const std::string& bytes) {
    io::byte_reader in(bytes, "pipeline state");
    // The learner's state checks the learner's configuration; these, what decides φ and the cumulants.
    require(in.get_string(bytes.size(), "the coder's configuration") == coder_configuration(),
            "pipeline state: it was saved by a pipeline with another coder (its ranges, layout, seed or options "
            "differ)");
    require(in.get_string(bytes.size(), "the questions' configuration") == questions_configuration(),
            "pipeline state: it was saved by a pipeline with other questions (their cumulants, gammas, lambdas or "
            "target policies differ)");
    const std::string_view learner_state = in.get_view(bytes.size(), "the learner's state");  // not copied
    const bool started = in.get<std::uint8_t>("the started flag") != 0;
    const auto active = in.get_vector<feature_index>(coder_.dimension(), "phi");
    Eigen::VectorXd scaled(scaled_.size());
    in.get_array(scaled.data(), static_cast<std::size_t>(scaled.size()), "the scaled readings");
    const auto clamps = in.get_vector<std::uint64_t>(coder_.input_count(), "the clamp counts");
    Eigen::VectorXd x = x_;
    if (off_policy()) in.get_array(x.data(), static_cast<std::size_t>(x.size()), "the readings");
    in.finish();
    require(clamps.size() == coder_.input_count(), "pipeline state: it has ", clamps.size(),
            " clamp counts, the coder ", coder_.input_count(), " inputs");
    sparse_features phi(coder_.dimension());
    phi.assign(active.begin(), active.end());  // checks every index
    learner_.restore_state(learner_state);     // the last thing that can throw
    phi_ = phi;
    scaled_ = scaled;
    x_ = x;
    coder_.restore_clamp_counts(clamps);
    started_ = started;
  }

 private:
  /// The coder's and the questions' configurations as bytes, for restore_state to compare; a part that cannot
  /// describe itself (no write_configuration) is known by its sizes only.
  std::string coder_configuration() const {
    io::byte_writer out;
    out.put<std::uint64_t>(coder_.dimension());
    out.put<std::uint64_t>(coder_.input_count());
    if constexpr (detail::has_write_configuration<Coder>::value) coder_.write_configuration(out);
    return std::move(out.bytes());
  }
  std::string questions_configuration() const {
    io::byte_writer out;
    out.put<std::uint64_t>(questions_.size());
    if constexpr (detail::has_write_configuration<Questions>::value) questions_.write_configuration(out);
    return std::move(out.bytes());
  }

  /// φ, the scaled readings (NaN where the coder does not tile), the cumulants and γ, sized once.
  void size_buffers() {
    const auto width = static_cast<Eigen::Index>(questions_.sensor_count());
    for (Eigen::VectorXd* v : {&scaled_, &scaled_next_, &x_, &x_next_})
      v->setConstant(width, std::numeric_limits<double>::quiet_NaN());
    phi_.reset(coder_.dimension());
    phi_next_.reset(coder_.dimension());
    cumulants_.setZero(static_cast<Eigen::Index>(learner_.size()));
    next_gammas_.setZero(static_cast<Eigen::Index>(learner_.group_count()));
    rhos_.setOnes(static_cast<Eigen::Index>(learner_.group_count()));
    rhos_next_ = rhos_;
  }

  /// The questions and the learner's step, from φ_t (phi_) to φ_{t+1} (phi_next_) and x_{t+1}, all checked;
  /// encoded: the coder made φ_{t+1}, so its clamps count; with_rhos: off-policy, with rhos_next_ (which
  /// becomes rhos_ only once the step's input is all checked).
  void learn(const Eigen::Ref<const Eigen::VectorXd>& x_next, bool encoded, bool with_rhos) {
    questions_.evaluate_fitted(observation{x_next, scaled_next_, phi_next_}, cumulants_, next_gammas_);
    if (with_rhos) rhos_ = rhos_next_;
    if (encoded) coder_.count_last_clamps();
    if (with_rhos) x_next_ = x_next;  // the raw readings are only for the target policies
    struct advance {  // φ_{t+1} becomes φ_t even when the learner throws, since its step was taken
      pipeline& p;
      ~advance() {
        std::swap(p.phi_, p.phi_next_);
        p.scaled_.swap(p.scaled_next_);
        p.x_.swap(p.x_next_);
      }
    } advance_after{*this};
    if (with_rhos)
      learner_.step_trusted(phi_, phi_next_, cumulants_, next_gammas_, rhos_);
    else
      learner_.step_trusted(phi_, phi_next_, cumulants_, next_gammas_);
  }

  static void require_fit(const Coder& coder, const Questions& questions) {
    require(questions.feature_dimension() == coder.dimension(), "pipeline: the questions are over ",
            questions.feature_dimension(), " features but the coder makes ", coder.dimension());
    require(questions.sensor_count() >= coder.input_count(), "pipeline: the questions see ", questions.sensor_count(),
            " readings but the coder tiles ", coder.input_count());
    require(questions.size() > 0, "pipeline: the questions are empty; add some before making the pipeline");
  }

  static Learner&& checked(const Coder& coder, const Questions& questions, learner_value& learner) {
    require_fit(coder, questions);
    require_learner_fits(questions, learner);
    return std::forward<Learner>(learner);  // moved when owned, the same reference when borrowed
  }

  /// Names the first thing in which an adopted learner differs from the one the questions would make.
  static void require_learner_fits(const Questions& questions, const learner_value& learner) {
    const auto differs = [](const char* what, auto in_learner, auto in_questions) {
      require(in_learner == in_questions, "pipeline: the learner does not fit the questions: it has ", in_learner, " ",
              what, ", the questions ", in_questions, "");
    };
    differs("features", learner.feature_dimension(), questions.feature_dimension());
    differs("GVFs", learner.size(), questions.size());
    differs("trace groups", learner.group_count(), questions.trace_groups().size());
    const auto describe = [](const trace_group& group) {
      std::ostringstream out;
      out << "lambda ";
      detail::put(out, group.lambda);
      if (group.constant_gamma) {
        out << " and gamma ";
        detail::put(out, *group.constant_gamma);
      } else {
        out << " and a state-dependent gamma";
      }
      return out.str();
    };
    for (std::size_t g = 0; g < learner.group_count(); ++g)
      require(learner.group(g) == questions.trace_groups()[g], "pipeline: the learner does not fit the questions: "
              "its trace group ", g, " has ", describe(learner.group(g)), ", the questions' ",
              describe(questions.trace_groups()[g]));
    for (std::size_t i = 0; i < learner.size(); ++i)
      require(learner.group_of(i) == questions.group_of()[i], "pipeline: the learner does not fit the questions: "
              "its GVF ", i, " uses trace group ", learner.group_of(i), ", the questions' ", questions.group_of()[i]);
  }

  void check_features(const sparse_features& phi, const char* name) const {
    require(phi.dimension() == coder_.dimension(), "pipeline: ", name, " has dimension ", phi.dimension(),
            ", expected ", coder_.dimension());
  }

  static learner_value make_learner(const Coder& coder, const Questions& questions,
                                    typename learner_value::parameters params, const bank_options& options) {
    require_fit(coder, questions);
    return learner_value(coder.dimension(), questions.trace_groups(), questions.group_of(), params, options);
  }

  void check_observation(const Eigen::Ref<const Eigen::VectorXd>& x, const char* name) const {
    require(x.size() == scaled_.size(), "pipeline: ", name, " has ", x.size(), " readings, expected ", scaled_.size());
    for (Eigen::Index i = 0; i < x.size(); ++i)
      require(std::isfinite(x[i]), "pipeline: reading ", i, " of ", name, " is not finite (", x[i], ")");
  }

  void encode(const Eigen::Ref<const Eigen::VectorXd>& x, sparse_features& phi, Eigen::VectorXd& scaled) {
    const auto tiled = static_cast<Eigen::Index>(coder_.input_count());
    coder_.encode_unchecked(x.head(tiled), phi);
    scaled.head(tiled) = coder_.scaled();
  }

  Coder coder_;
  Questions questions_;
  Learner learner_;
  sparse_features phi_, phi_next_;
  Eigen::VectorXd scaled_, scaled_next_, x_, x_next_;  // x: the raw readings, for the target policies
  vector cumulants_, next_gammas_, rhos_, rhos_next_;
  bool started_ = false;
};

/// The coder of a pipeline whose features are computed elsewhere and passed to start(x, φ) and
/// step(x, φ): it tiles and scales nothing; its only property is n.
class features_given {
 public:
  explicit features_given(std::size_t dimension) : dimension_(dimension) {
    require(dimension > 0 && dimension <= sparse_features::max_dimension, "features_given: dimension must be in [1, ",
            sparse_features::max_dimension, "], got ", dimension);
  }
  std::size_t dimension() const noexcept { return dimension_; }
  std::size_t input_count() const noexcept { return 0; }
  void encode_unchecked(const Eigen::Ref<const Eigen::VectorXd>& /*x*/, sparse_features& /*out*/) {
    fail("pipeline: its features are given: pass phi to start(x, phi) and step(x, phi)");
  }
  const Eigen::VectorXd& scaled() const noexcept { return none_; }
  void count_last_clamps() noexcept {}
  const std::vector<std::uint64_t>& clamp_counts() const noexcept { return no_counts_; }
  void restore_clamp_counts(const std::vector<std::uint64_t>& counts) {
    require(counts.empty(), "features_given: it counts no clamps, got ", counts.size());
  }

 private:
  std::size_t dimension_;
  Eigen::VectorXd none_;
  std::vector<std::uint64_t> no_counts_;
};

/// A pipeline whose learner is a learner_bank<Scalar, Learner> (float or double; TD(λ), GTD(λ), ...).
template <class Scalar, class Coder, class Questions, class Learner>
pipeline<Coder, Questions, learner_bank<Scalar, Learner>> make_pipeline(Coder coder, Questions questions,
                                                                        Learner params) {
  return pipeline<Coder, Questions, learner_bank<Scalar, Learner>>(std::move(coder), std::move(questions), params);
}

}  // namespace nexting
