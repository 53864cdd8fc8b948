#pragma once
// A learner's parameters from the keyword arguments that nexting.LearnerBank and nexting.Pipeline share.
#include <optional>
#include <string>

#include "common.hpp"
#include "nexting/learn/bank_options.hpp"

namespace nexting::python {

/// The keyword arguments every learner takes (beta only the gradient-TD ones).
struct learner_options {
  double alpha = 0.1;
  std::optional<double> beta;
  bool alpha_bound = false;
  double renormalise_below = 0.0;
  double trace_floor = 1e-20;
  bool follow_changes = true;
  count rebase_every{1000};
  count fold_epochs{8};
};

/// The bank's options among the keyword arguments; the bank checks their ranges when it is made.
inline bank_options bank_options_of(const learner_options& o) {
  bank_options options;
  options.renormalise_below = o.renormalise_below;
  options.trace_floor = o.trace_floor;
  options.follow_changes = o.follow_changes;
  options.rebase_every = o.rebase_every;
  options.fold_epochs = o.fold_epochs;
  return options;
}

/// Learner's parameters from the options; `who` and `learner_name` name the caller and the learner in errors.
/// The learner itself checks the values' ranges when the bank is made.
template <class Learner>
Learner learner_parameters(const learner_options& o, const char* who, const std::string& learner_name) {
  Learner params;
  params.alpha = o.alpha;
  params.alpha_bound = o.alpha_bound;
  if constexpr (Learner::two_weight_vectors) {
    detail::require(o.beta.has_value(), who, ": learner '", learner_name,
                    "' has a second weight vector: pass beta, its step size");
    params.beta = *o.beta;
  } else {
    detail::require(!o.beta.has_value(), who, ": beta is the second step size of 'gtd' and 'tdc'; learner '",
                    learner_name, "' has none");
  }
  return params;
}

/// The options that make a bank with these parameters and bank options (the inverse of learner_parameters
/// and bank_options_of): for pickling.
template <class Learner>
learner_options options_of(const Learner& params, const bank_options& bank) {
  learner_options o;
  o.alpha = params.alpha;
  o.alpha_bound = params.alpha_bound;
  o.renormalise_below = bank.renormalise_below;
  o.trace_floor = bank.trace_floor;
  o.follow_changes = bank.follow_changes;
  o.rebase_every = count{bank.rebase_every};
  o.fold_epochs = count{bank.fold_epochs};
  if constexpr (Learner::two_weight_vectors) o.beta = params.beta;
  return o;
}

}  // namespace nexting::python
