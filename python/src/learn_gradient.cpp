// The gradient-TD learner banks, GTD(lambda) and TDC, in float32 and float64 (a file of their own, so that
// the bindings compile in parallel).
#include "bank_bindings.hpp"
#include "nexting/learn/gtd_lambda.hpp"
#include "nexting/learn/tdc.hpp"

namespace nexting::python {

void bind_gradient_banks(py::module_& m) {
  bind_bank<float, gtd_lambda>(m, "GTDBankFloat32", "gtd", "GTD(lambda)");
  bind_bank<double, gtd_lambda>(m, "GTDBankFloat64", "gtd", "GTD(lambda)");
  bind_bank<float, tdc>(m, "TDCBankFloat32", "tdc", "TDC (GTD(lambda) with lambda = 0)");
  bind_bank<double, tdc>(m, "TDCBankFloat64", "tdc", "TDC (GTD(lambda) with lambda = 0)");
}

}  // namespace nexting::python
