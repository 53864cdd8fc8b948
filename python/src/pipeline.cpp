// nexting.Pipeline's C++ part for the TD(lambda) learners (accumulating, replacing and dutch traces);
// the gradient-TD ones are in pipeline_gradient.cpp, so that the bindings compile in parallel.
#include "pipeline_bindings.hpp"
#include "nexting/learn/replacing_td_lambda.hpp"
#include "nexting/learn/true_online_td_lambda.hpp"

namespace nexting::python {

void bind_pipeline(py::module_& m) {
  bind_pipelines_of<td_lambda>(m, "TD", "td");
  bind_pipelines_of<replacing_td_lambda>(m, "ReplacingTD", "replacing_td");
  bind_pipelines_of<true_online_td_lambda>(m, "TrueOnlineTD", "true_online_td");
  bind_gradient_pipelines(m);
}

}  // namespace nexting::python
