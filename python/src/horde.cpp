// nexting.Horde's C++ part (horde.hpp), bound.
#include "horde.hpp"
#include <limits>
#include <utility>

#include "nexting/distributed/shards.hpp"
#include "nexting/learn/learners.hpp"

namespace nexting::python {

namespace {

/// Horde.run with whichever learner bank it is given: the first of the bank types that it is.
template <class Bank, class... Others>
py::object run_with(const py_horde& h, const py::object& bank, const py::handle& rows, const py::handle& phis,
                    const py::object& record, bool td_errors) {
  if (py::isinstance<Bank>(bank)) return h.run(bank.cast<Bank&>(), rows, phis, record, td_errors);
  if constexpr (sizeof...(Others) > 0) {
    return run_with<Others...>(h, bank, rows, phis, record, td_errors);
  } else {
    throw py::type_error("Horde.run: bank must be a LearnerBank (of any learner), got " +
                         py::str(py::type::of(bank).attr("__name__")).cast<std::string>());
  }
}

/// run_with over the float32 and float64 banks of every learner of the list.
template <class... Learners>
py::object run_with_any(std::tuple<Learners...>*, const py_horde& h, const py::object& bank, const py::handle& rows,
                        const py::handle& phis, const py::object& record, bool td_errors) {
  return run_with<py_bank<float, Learners>..., py_bank<double, Learners>...>(h, bank, rows, phis, record, td_errors);
}

}  // namespace

void bind_horde(py::module_& m) {
  m.def(
      "_shard_ranges",
      [](const py::handle& group_of, count shards) {
        const std::vector<std::size_t> groups =
            indices_from(group_of, "shard_ranges: group_of", std::numeric_limits<std::size_t>::max(), "groups");
        std::vector<std::pair<std::size_t, std::size_t>> out;
        for (const auto& r : nexting::distributed::shard_ranges(groups, shards)) out.emplace_back(r.first, r.last);
        return out;
      },
      py::arg("group_of"), py::arg("shards"),
      "The GVFs [first, last) of each of `shards` processes for a Horde whose GVF i has trace group "
      "group_of[i]: contiguous, as even as can be, cut at a trace-group boundary when one is within P / 4K "
      "(C++ nexting::distributed::shard_ranges; use nexting.mpi.shard_ranges).");
  py::class_<py_horde>(m, "_Horde", "The C++ part of nexting.Horde; use that class.")
      .def(py::init([](count sensors, count features, std::vector<std::string> signals,
                       std::vector<std::string> gamma_functions, std::vector<std::string> policies) {
             return std::make_unique<py_horde>(sensors, features, std::move(signals), std::move(gamma_functions),
                                               std::move(policies));
           }),
           py::arg("sensor_count"), py::arg("feature_dimension"), py::arg("signals"),
           py::arg("gamma_functions"), py::arg("policies") = std::vector<std::string>{})
      .def("_add", &py_horde::add, py::arg("kind"), py::arg("target"), py::arg("signal"), py::arg("gamma"),
           py::arg("lambda_"), py::arg("policy") = std::string{})
      .def("_evaluate", &py_horde::evaluate, py::arg("row"), py::arg("phi_next"))
      .def("_evaluate_batch", &py_horde::evaluate_batch, py::arg("rows"), py::arg("phis"))
      .def(
          "_run",
          [](const py_horde& h, const py::object& bank, const py::handle& rows, const py::handle& phis,
             const py::object& record, bool td_errors) {
            return run_with_any(static_cast<learner_types*>(nullptr), h, bank, rows, phis, record, td_errors);
          },
          py::arg("bank"), py::arg("rows"), py::arg("phis"), py::arg("record"), py::arg("td_errors"))
      .def("_rhos_batch", &py_horde::rhos_batch, py::arg("rows"), py::arg("phis"))
      .def("__len__", &py_horde::size)
      .def_property_readonly("size", &py_horde::size, "P, the number of questions.")
      .def_property_readonly("sensor_count", &py_horde::sensor_count, "d, the sensors of an observation.")
      .def_property_readonly("feature_dimension", &py_horde::feature_dimension, "n, the dimension of phi.")
      .def_property_readonly("signals", &py_horde::signals, "The names of the extra cumulant signals.")
      .def_property_readonly("gamma_functions", &py_horde::gamma_functions,
                             "The names of the state-dependent gammas.")
      .def_property_readonly("policies", &py_horde::policies, "The names of the target policies.")
      .def_property_readonly("trace_groups", &py_horde::trace_groups,
                             "The distinct traces the questions need (TraceGroup list).")
      .def_property_readonly(
          "group_of",
          [](const py_horde& h) { return array_of<std::int64_t>(h.group_of()); },
          "The trace group of each question.")
      .def_property_readonly(
          "questions",
          [](const py_horde& h) {
            py::list out;
            for (const question_info& q : h.questions()) {
              py::dict d;
              d["kind"] = q.kind;
              if (q.kind == "signal")
                d["target"] = q.signal;
              else
                d["target"] = q.target;
              if (q.gamma)
                d["gamma"] = *q.gamma;
              else
                d["gamma"] = q.gamma_function;
              d["lambda_"] = q.lambda;
              d["policy"] = q.policy.empty() ? py::object(py::none()) : py::object(py::str(q.policy));
              out.append(d);
            }
            return out;
          },
          "Every question as a dict: kind ('sensor', 'scaled_sensor', 'feature' or 'signal'), target, gamma (a number or a "
          "gamma function's name), lambda_ and policy (a target policy's name, or None on-policy).");
}

}  // namespace nexting::python
