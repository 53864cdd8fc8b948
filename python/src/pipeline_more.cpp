// nexting.Pipeline's C++ part for the other half of the learner list (pipeline.cpp binds the first).
#include "pipeline_bindings.hpp"
#include "nexting/learn/learners.hpp"

namespace nexting::python {

void bind_more_pipelines(py::module_& m) {
  for_each_learner_in_part<1, 2>([&](const auto& entry) { bind_pipelines_of(m, entry); });
}

}  // namespace nexting::python
