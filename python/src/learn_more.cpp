// The other half of the learner banks of the list (learn.cpp binds the first), in float32 and float64.
#include "bank_bindings.hpp"
#include "nexting/learn/learners.hpp"

namespace nexting::python {

void bind_more_banks(py::module_& m) {
  for_each_learner_in_part<1, 2>([&](const auto& entry) { bind_banks_of(m, entry); });
}

}  // namespace nexting::python
