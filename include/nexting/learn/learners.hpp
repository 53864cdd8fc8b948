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

/// A learner's entry in the list: the name that users choose it by, the names of its Python classes
/// (<bank_class>Float32 and Float64, and the pipelines' _Pipeline<pipeline_class>Float32 and Float64),
/// and what it is, in words.
template <class Learner>
struct learner_entry {
  using type = Learner;
  std::string_view name, bank_class, pipeline_class, description;
};

/// Every learner, in the order that the docs and the Python API list them. Each entry's type is the
/// learner's parameter struct; a bank of it is learner_bank<Scalar, Learner>.
inline constexpr auto learners = std::make_tuple(
    learner_entry<td_lambda>{"td", "LearnerBank", "TD", "linear TD(lambda) with accumulating traces"},
    learner_entry<replacing_td_lambda>{"replacing_td", "ReplacingTDBank", "ReplacingTD", "TD(lambda) with replacing traces"},
    learner_entry<true_online_td_lambda>{"true_online_td", "TrueOnlineTDBank", "TrueOnlineTD",
                                         "true-online TD(lambda) with dutch traces"},
    learner_entry<gtd_lambda>{"gtd", "GTDBank", "GTD", "GTD(lambda)"},
    learner_entry<tdc>{"tdc", "TDCBank", "TDC", "TDC (GTD(lambda) with lambda = 0)"},
    learner_entry<emphatic_td_lambda>{"etd", "EmphaticTDBank", "EmphaticTD", "emphatic TD(lambda)"});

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

/// Calls visit(entry) for the learners whose place k in the list has k % Parts == Part, and instantiates
/// it for those alone: for work split over translation units that compile in parallel (the bindings).
template <std::size_t Part, std::size_t Parts, class Visit, std::size_t... K>
void for_each_learner_in_part(Visit&& visit, std::index_sequence<K...>) {
  const auto in_part = [&](auto k) {
    if constexpr (decltype(k)::value % Parts == Part) visit(std::get<decltype(k)::value>(learners));
  };
  (in_part(std::integral_constant<std::size_t, K>{}), ...);
}
template <std::size_t Part, std::size_t Parts, class Visit>
void for_each_learner_in_part(Visit&& visit) {
  for_each_learner_in_part<Part, Parts>(visit, std::make_index_sequence<std::tuple_size_v<std::decay_t<decltype(learners)>>>{});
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
