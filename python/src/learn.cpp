// Trace groups, the list of learners, and half of the learner banks in float32 and float64 (the other half
// is in learn_more.cpp, so that the bindings compile in parallel).
#include <sstream>

#include "bank_bindings.hpp"
#include "nexting/learn/learners.hpp"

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

  m.def(
      "_learners",
      [] {
        py::list out;
        for_each_learner([&](const auto& entry) {
          using learner = typename std::decay_t<decltype(entry)>::type;
          out.append(py::make_tuple(std::string(entry.name), std::string(entry.bank_class),
                                    std::string(entry.pipeline_class), std::string(entry.description),
                                    learner::two_weight_vectors));
        });
        return out;
      },
      "The learners, from C++'s one list (nexting/learn/learners.hpp): (name, bank class stem, pipeline class "
      "stem, description, whether it takes beta) each.");
  for_each_learner_in_part<0, 2>([&](const auto& entry) { bind_banks_of(m, entry); });
  bind_more_banks(m);
}

}  // namespace nexting::python
