// nexting.Pipeline's C++ part for half of the learner list; the other half is in pipeline_more.cpp, so
// that the bindings compile in parallel.
#include "pipeline_bindings.hpp"
#include "nexting/learn/learners.hpp"

namespace nexting::python {

void bind_pipeline(py::module_& m) {
  for_each_learner_in_part<0, 2>([&](const auto& entry) { bind_pipelines_of(m, entry); });
  bind_more_pipelines(m);
}

}  // namespace nexting::python
