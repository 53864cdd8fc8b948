// Trace groups, and the TD(λ) learner banks (accumulating, replacing and dutch traces) in float32 and
// float64; the gradient-TD banks are in learn_gradient.cpp.
#include <sstream>

#include "bank_bindings.hpp"
#include "nexting/learn/replacing_td_lambda.hpp"
#include "nexting/learn/true_online_td_lambda.hpp"

namespace nexting::python {

namespace {

std::string describe(const trace_group& g) {
  std::ostringstream out;
  out << "TraceGroup(gamma=";
  if (g.constant_gamma)
    out << *g.constant_gamma;
  else
    out << "None";
  out << ", lambda_=" << g.lambda << ")";
  return out.str();
}

}  // namespace

void bind_learn(py::module_& m) {
  py::class_<trace_group>(m, "TraceGroup",
                          "One eligibility trace, shared by the GVFs with the same gamma and the same lambda: "
                          "TraceGroup(gamma, lambda_), in the order of C++'s trace_group::constant(gamma, lambda). "
                          "gamma is a constant, or None for a state-dependent gamma whose values gamma_{t+1} are "
                          "passed to every step.")
      .def(py::init([](std::optional<double> gamma, double lambda) {
             trace_group g{lambda, gamma};
             g.validate();
             return g;
           }),
           py::arg("gamma"), py::arg("lambda_"))
      .def_readonly("lambda_", &trace_group::lambda, "lambda, the trace decay.")
      .def_readonly("gamma", &trace_group::constant_gamma, "The constant gamma, or None if state-dependent.")
      // is_operator: against another type Python gets NotImplemented (so `g in [None]` is False), not TypeError.
      .def("__eq__", [](const trace_group& a, const trace_group& b) { return a == b; }, py::is_operator())
      .def("__repr__", &describe)
      .def(py::pickle([](const trace_group& g) { return py::make_tuple(g.constant_gamma, g.lambda); },
                      [](const py::tuple& t) {
                        detail::require(t.size() == 2, "TraceGroup: a pickled state has 2 items, got ", t.size());
                        trace_group g{t[1].cast<double>(), t[0].cast<std::optional<double>>()};
                        g.validate();
                        return g;
                      }));

  bind_bank<float, td_lambda>(m, "LearnerBankFloat32", "td", "linear TD(lambda) with accumulating traces");
  bind_bank<double, td_lambda>(m, "LearnerBankFloat64", "td", "linear TD(lambda) with accumulating traces");
  bind_bank<float, replacing_td_lambda>(m, "ReplacingTDBankFloat32", "replacing_td", "TD(lambda) with replacing traces");
  bind_bank<double, replacing_td_lambda>(m, "ReplacingTDBankFloat64", "replacing_td", "TD(lambda) with replacing traces");
  bind_bank<float, true_online_td_lambda>(m, "TrueOnlineTDBankFloat32", "true_online_td",
                                          "true-online TD(lambda) with dutch traces");
  bind_bank<double, true_online_td_lambda>(m, "TrueOnlineTDBankFloat64", "true_online_td",
                                           "true-online TD(lambda) with dutch traces");
  bind_gradient_banks(m);
}

}  // namespace nexting::python
