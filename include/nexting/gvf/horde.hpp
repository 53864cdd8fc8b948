#pragma once
// A Horde: a set of GVF questions, composed at compile time from the question types it may hold, e.g.
//
//   using sensor_gvf = nexting::gvf<nexting::sensor_cumulant>;
//   using feature_gvf = nexting::gvf<nexting::feature_cumulant>;
//   nexting::horde<sensor_gvf, feature_gvf> h(sensor_count, n);
//   h.add(sensor_gvf{{3}, {0.95}, 0.9});
//
// Each step it computes every cumulant r_{t+1} and the γ_{t+1} of every shared trace from the next
// observation, without virtual calls: questions of one type are kept together and looped over
// directly; off-policy, also ρ_t of every trace from the action the behaviour took. It groups the
// questions by trace (same γ or γ-function name, same λ, same target policy): the trace groups and
// group_of that a learner bank for them is made from (the pipeline makes it).

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/gvf/gamma.hpp"
#include "nexting/gvf/observation.hpp"
#include "nexting/gvf/policy.hpp"
#include "nexting/gvf/question.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/learn/trace_group.hpp"

namespace nexting {

namespace detail {
template <class Q>
struct is_gvf : std::false_type {};
template <class C, class G, class P>
struct is_gvf<gvf<C, G, P>> : std::true_type {};
}  // namespace detail

template <class... Questions>
class horde {
  static_assert(sizeof...(Questions) > 0, "a horde needs at least one question type");
  static_assert((detail::is_gvf<Questions>::value && ...), "every parameter of horde must be a nexting::gvf<C, G, P>");

 public:
  horde(std::size_t sensor_count, std::size_t feature_dimension)
      : sensor_count_(sensor_count), feature_dimension_(feature_dimension) {
    detail::require(sensor_count > 0, "horde: sensor_count must be > 0");
    detail::require(feature_dimension > 0, "horde: feature_dimension must be > 0");
  }

  /// Adds a question and returns its GVF index. Throws, leaving the horde unchanged, if the question
  /// is invalid (γ or λ outside [0, 1], a sensor or feature index out of range).
  template <class Question>
  std::size_t add(Question question) {
    constexpr std::size_t position = index_of<Question>();
    static_assert(position < sizeof...(Questions), "this question type is not one of the horde's question types");
    question.validate();
    detail::validate_if_possible(question.cumulant, sensor_count_, feature_dimension_);

    trace_key key{is_constant_gamma_v<typename Question::gamma_type>, 0.0, {}, question.lambda, {}};
    if constexpr (is_constant_gamma_v<typename Question::gamma_type>)
      key.gamma = question.gamma.value;
    else
      key.name = question.gamma.name;
    if constexpr (is_target_policy_v<typename Question::policy_type>) key.policy = question.policy.name;
    std::size_t group = 0;
    while (group < keys_.size() && !(keys_[group] == key)) ++group;
    const bool new_group = group == keys_.size();

    const std::size_t index = group_of_.size();
    std::get<position>(questions_).push_back({std::move(question), index, group, new_group});
    group_of_.push_back(group);
    if (new_group) {
      if (!key.policy.empty()) off_policy_ = true;
      keys_.push_back(key);
      groups_.push_back(key.constant ? trace_group::constant(key.gamma, key.lambda)
                                     : trace_group::state_dependent(key.lambda));
    }
    return index;
  }

  /// P, the number of questions.
  std::size_t size() const noexcept { return group_of_.size(); }
  std::size_t sensor_count() const noexcept { return sensor_count_; }
  std::size_t feature_dimension() const noexcept { return feature_dimension_; }
  /// The distinct traces the questions need, and the trace of each question.
  const std::vector<trace_group>& trace_groups() const noexcept { return groups_; }
  const std::vector<std::size_t>& group_of() const noexcept { return group_of_; }
  /// Whether some question has a target policy other than the behaviour (then the learner needs ρ).
  bool off_policy() const noexcept { return off_policy_; }
  /// The name of trace group g's target policy, empty for the behaviour itself.
  const std::string& policy_of_group(std::size_t g) const {
    detail::require(g < keys_.size(), "horde: trace group ", g, " is out of range for ", keys_.size(), " trace groups");
    return keys_[g].policy;
  }

  /// ρ_t = π(a_t|s_t)/μ(a_t|s_t) of every trace group, for the action the behaviour took at the observation
  /// `now` (s_t): 1 for the on-policy groups. Throws invalid_input, naming the policy, if μ is not in
  /// (0, 1], a target policy's probability is not in [0, 1], or ρ is too large for Scalar (a tiny μ). rhos is
  /// resized when needed.
  template <class Scalar>
  void evaluate_rhos(const observation& now, const behaviour_action& taken, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& rhos) const {
    taken.validate();
    rhos.setOnes(static_cast<Eigen::Index>(groups_.size()));
    if (!off_policy_) return;
    std::apply([&](const auto&... lists) { (rho_list(lists, now, taken, rhos), ...); }, questions_);
  }

  /// What a saved state of a pipeline over these questions must match: every question's kind, cumulant
  /// (its sensor or feature, for the named cumulants; a callable is known only by its kind), γ, λ and
  /// target policy, with its GVF index and trace group.
  void write_configuration(io::byte_writer& out) const {
    out.put<std::uint64_t>(sensor_count_);
    out.put<std::uint64_t>(feature_dimension_);
    out.put<std::uint64_t>(size());
    std::uint64_t kind = 0;
    std::apply([&](const auto&... lists) { (write_list(out, lists, kind++), ...); }, questions_);
  }

  /// r_{t+1} of every question and γ_{t+1} of every trace group, from the next observation. The
  /// vectors are resized when needed, so reusing them allocates nothing. Throws invalid_input if the
  /// observation does not fit the horde, or a cumulant is not finite (in Scalar) or a γ-function leaves
  /// [0, 1]: what comes out is fit for learner_bank::step_trusted.
  template <class Scalar>
  void evaluate(const observation& next, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& cumulants,
                Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& next_gammas) const {
    check_observation(next);
    evaluate_fitted(next, cumulants, next_gammas);
  }

  /// Throws invalid_input unless the observation has sensor_count() sensors, as many scaled ones, and
  /// features of dimension feature_dimension().
  void check_observation(const observation& next) const {
    detail::require(static_cast<std::size_t>(next.sensors.size()) == sensor_count_, "horde: the observation has ",
                    next.sensors.size(), " sensors, expected ", sensor_count_);
    detail::require(next.scaled_sensors.size() == next.sensors.size(), "horde: the observation has ",
                    next.scaled_sensors.size(), " scaled sensors, expected one per sensor (", sensor_count_, ")");
    detail::require(next.features.dimension() == feature_dimension_, "horde: the observation's features have dimension ",
                    next.features.dimension(), ", expected ", feature_dimension_);
  }

  /// evaluate for an observation whose sizes the caller knows fit (the pipeline checks them once, when
  /// it is made); the cumulants and γ are still checked, as only they can go wrong per step.
  template <class Scalar>
  void evaluate_fitted(const observation& next, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& cumulants,
                       Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& next_gammas) const {
    cumulants.resize(static_cast<Eigen::Index>(size()));
    next_gammas.resize(static_cast<Eigen::Index>(groups_.size()));
    for (std::size_t g = 0; g < groups_.size(); ++g)
      if (groups_[g].constant_gamma) next_gammas[static_cast<Eigen::Index>(g)] = static_cast<Scalar>(*groups_[g].constant_gamma);
    std::apply([&](const auto&... lists) { (evaluate_list(lists, next, cumulants, next_gammas), ...); }, questions_);
  }

  /// The questions [first, last) as a horde of their own, GVF first + k as its GVF k, with the trace groups
  /// of those questions in the order they first appear there. A shard of a Horde split across processes
  /// (distributed/): its questions learn exactly as in the whole, since GVFs are independent given φ.
  horde subset(std::size_t first, std::size_t last) const {
    detail::require(first <= last && last <= size(), "horde: the subset [", first, ", ", last,
                    ") is out of range for ", size(), " questions");
    horde out(sensor_count_, feature_dimension_);
    std::vector<std::function<void()>> adds(last - first);
    std::apply([&](const auto&... lists) { (collect(lists, first, last, out, adds), ...); }, questions_);
    for (const auto& add : adds) add();  // in GVF order, so that the indices and groups follow it
    return out;
  }

 private:
  struct trace_key {
    bool constant;
    double gamma;
    std::string name;
    double lambda;
    std::string policy;  // empty: on-policy
    bool operator==(const trace_key& o) const {
      return constant == o.constant && gamma == o.gamma && name == o.name && lambda == o.lambda && policy == o.policy;
    }
  };

  template <class Question>
  struct entry {
    Question question;
    std::size_t index;        // the GVF index
    std::size_t group;        // its trace group
    bool evaluates_gamma;     // the first question of its group computes the group's γ_{t+1} and ρ_t
  };

  template <class Question, std::size_t I = 0>
  static constexpr std::size_t index_of() {
    if constexpr (I == sizeof...(Questions))
      return I;
    else if constexpr (std::is_same_v<Question, std::tuple_element_t<I, std::tuple<Questions...>>>)
      return I;
    else
      return index_of<Question, I + 1>();
  }

  template <class List, class Scalar>
  void evaluate_list(const List& list, const observation& next, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& cumulants,
                     Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& next_gammas) const {
    for (const auto& e : list) {
      const double r = e.question.cumulant(next);
      detail::require(std::isfinite(static_cast<Scalar>(r)), "horde: the cumulant of GVF ", e.index,
                      " is not finite (", r, sizeof(Scalar) < sizeof(double) && std::isfinite(r) ? " in float" : "", ")");
      cumulants[static_cast<Eigen::Index>(e.index)] = static_cast<Scalar>(r);
      using gamma_type = typename std::decay_t<decltype(e.question)>::gamma_type;
      if constexpr (!is_constant_gamma_v<gamma_type>) {
        if (e.evaluates_gamma) {
          const double gamma = e.question.gamma(next);
          detail::require(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0, "horde: gamma function '",
                          e.question.gamma.name, "' returned ", gamma, "; it must be in [0, 1]");
          next_gammas[static_cast<Eigen::Index>(e.group)] = static_cast<Scalar>(gamma);
        }
      }
    }
  }

  template <class List>
  static void collect(const List& list, std::size_t first, std::size_t last, horde& out,
                      std::vector<std::function<void()>>& adds) {
    for (const auto& e : list)
      if (e.index >= first && e.index < last) adds[e.index - first] = [&out, q = e.question] { out.add(q); };
  }

  template <class List>
  static void write_list(io::byte_writer& out, const List& list, std::uint64_t kind) {
    for (const auto& e : list) {
      out.put(kind);
      out.put<std::uint64_t>(e.index);
      out.put<std::uint64_t>(e.group);
      write_part(out, e.question.cumulant);
      write_part(out, e.question.gamma);
      out.put(e.question.lambda);
      write_part(out, e.question.policy);
    }
  }
  static void write_part(io::byte_writer& out, const sensor_cumulant& c) { out.put<std::uint64_t>(c.sensor); }
  static void write_part(io::byte_writer& out, const scaled_sensor_cumulant& c) { out.put<std::uint64_t>(c.sensor); }
  static void write_part(io::byte_writer& out, const feature_cumulant& c) { out.put<std::uint64_t>(c.feature); }
  static void write_part(io::byte_writer& out, const constant_gamma& g) { out.put(g.value); }
  template <class Function>
  static void write_part(io::byte_writer& out, const state_gamma<Function>& g) { out.put_string(g.name); }
  static void write_part(io::byte_writer&, const on_policy&) {}
  template <class Function>
  static void write_part(io::byte_writer& out, const target_policy<Function>& p) { out.put_string(p.name); }
  /// Any other cumulant (a plain callable): its kind, the question list, says all that is known of it.
  template <class Other>
  static void write_part(io::byte_writer&, const Other&) {}

  template <class List, class Scalar>
  void rho_list(const List& list, const observation& now, const behaviour_action& taken,
                Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& rhos) const {
    using policy_type = typename std::decay_t<decltype(list.front().question)>::policy_type;
    if constexpr (is_target_policy_v<policy_type>) {
      for (const auto& e : list) {
        if (!e.evaluates_gamma) continue;
        const double pi = e.question.policy(now, taken.action);
        detail::require(std::isfinite(pi) && pi >= 0.0 && pi <= 1.0, "horde: target policy '", e.question.policy.name,
                        "' gave probability ", pi, " to action ", taken.action, "; it must be in [0, 1]");
        // μ may be tiny: ρ must still be a number the learner can hold
        const auto rho = static_cast<Scalar>(pi / taken.probability);
        detail::require(std::isfinite(rho), "horde: rho = pi / mu of target policy '", e.question.policy.name, "' is ",
                        pi, " / ", taken.probability, ", too large for ", sizeof(Scalar) < sizeof(double) ? "float" : "double",
                        " (the behaviour's probability is too small)");
        rhos[static_cast<Eigen::Index>(e.group)] = rho;
      }
    }
  }

  std::size_t sensor_count_, feature_dimension_;
  std::tuple<std::vector<entry<Questions>>...> questions_;
  std::vector<trace_key> keys_;
  std::vector<trace_group> groups_;
  std::vector<std::size_t> group_of_;
  bool off_policy_ = false;
};

}  // namespace nexting
