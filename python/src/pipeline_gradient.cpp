// nexting.Pipeline's C++ part for the gradient-TD learners, GTD(lambda) and TDC.
#include "pipeline_bindings.hpp"
#include "nexting/learn/gtd_lambda.hpp"
#include "nexting/learn/tdc.hpp"

namespace nexting::python {

void bind_gradient_pipelines(py::module_& m) {
  bind_pipelines_of<gtd_lambda>(m, "GTD", "gtd");
  bind_pipelines_of<tdc>(m, "TDC", "tdc");
}

}  // namespace nexting::python
