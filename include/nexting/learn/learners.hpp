#pragma once
// The one list of the bank's learners. Everything that offers a choice of learner (the Python classes and
// their stubs, the main job's --learner, the templated tests, the benchmarks and the docs' tables) takes
// it from here, so that a new learner is one header and one entry below.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "nexting/core/check.hpp"
#include "nexting/learn/emphatic_td_lambda.hpp"
#include "nexting/learn/gtd_lambda.hpp"
#include "nexting/learn/replacing_td_lambda.hpp"
#include "nexting/learn/td_lambda.hpp"
#include "nexting/learn/tdc.hpp"
#include "nexting/learn/true_online_td_lambda.hpp"

namespace nexting {

/// A learner's entry in the list: the name that users choose it by, the stem of its Python classes
/// (<stem>BankFloat32, <stem>Float64 pipelines...) and what it is, in words.
template <class Learner>
struct learner_entry {
  using type = Learner;
  std::string_view name, class_stem, description;
};

/// Every learner, in the order that the docs and the Python API list them. Each entry's type is the
/// learner's parameter struct; a bank of it is learner_bank<Scalar, Learner>.
inline constexpr auto learners = std::make_tuple(
    learner_entry<td_lambda>{"td", "TD", "linear TD(lambda) with accumulating traces"},
    learner_entry<replacing_td_lambda>{"replacing_td", "ReplacingTD", "TD(lambda) with replacing traces"},
    learner_entry<true_online_td_lambda>{"true_online_td", "TrueOnlineTD", "true-online TD(lambda) with dutch traces"},
    learner_entry<gtd_lambda>{"gtd", "GTD", "GTD(lambda)"},
    learner_entry<tdc>{"tdc", "TDC", "TDC (GTD(lambda) with lambda = 0)"},
    learner_entry<emphatic_td_lambda>{"etd", "EmphaticTD", "emphatic TD(lambda)"});

/// The list's learner types, for Catch2's TEMPLATE_LIST_TEST_CASE and other type lists.
namespace detail {
template <class Entries>
struct types_of_entries;
template <class... Learners>
struct types_of_entries<std::tuple<learner_entry<Learners>...>> {
  using type = std::tuple<Learners...>;
};
}  // namespace detail
using learner_types = typename detail::types_of_entries<std::decay_t<decltype(learners)>>::type;

/// Calls visit(entry) for every learner of the list, in order.
template <class Visit>
void for_each_learner(Visit&& visit) {
  std::apply([&](const auto&... entry) { (visit(entry), ...); }, learners);
}

/// The list's names, joined by ", " (for errors that say what may be chosen).
inline std::string learner_names() {
  std::string names;
  for_each_learner([&](const auto& entry) {
    if (!names.empty()) names += ", ";
    names += entry.name;
  });
  return names;
}

/// Calls visit(entry) for the learner named `name`, and returns what it returns; throws
/// std::invalid_argument naming the learners when there is none of that name.
template <class Visit>
auto with_learner(std::string_view name, Visit&& visit) {
  using result = decltype(visit(std::get<0>(learners)));
  if constexpr (std::is_void_v<result>) {
    bool found = false;
    for_each_learner([&](const auto& entry) {
      if (!found && entry.name == name) {
        found = true;
        visit(entry);
      }
    });
    detail::require(found, "unknown learner '", name, "': the learners are ", learner_names());
  } else {
    std::optional<result> out;
    for_each_learner([&](const auto& entry) {
      if (!out && entry.name == name) out.emplace(visit(entry));
    });
    detail::require(out.has_value(), "unknown learner '", name, "': the learners are ", learner_names());
    return std::move(*out);
  }
}

}  // namespace nexting
