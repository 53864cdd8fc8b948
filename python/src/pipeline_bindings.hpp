#pragma once
// nexting.Pipeline's C++ part: the library's pipeline class template instantiated with the tile coder,
// the runtime horde of horde.hpp and a learner bank of any learner, float32 or float64. It holds copies
// of the coder and the questions taken when it is made, so later changes to either do not reach it; a
// lock guards it, and batches run without the GIL on private copies of their rows.
//
// A row is [sensors | signals | gamma values | target policies' pi | the behaviour's mu] as the Horde
// builds it. In a Pipeline row the policies' and the behaviour's columns hold the probabilities of the
// step that *leads to* that row, pi(a_t|s_t) and mu(a_t|s_t): a caller that steps in real time knows them
// then. Each trace group's rho_t = pi/mu is formed here and given to the pipeline's step_with_rhos.
#include <sstream>

#include "features.hpp"
#include "horde.hpp"
#include "learner_options.hpp"
#include "nexting/pipeline/pipeline.hpp"

namespace nexting::python {

template <class Scalar, class Learner>
struct py_pipeline {
  using type = pipeline<tile_coder, runtime_horde, learner_bank<Scalar, Learner>>;
  using vector = typename type::vector;
  type p;
  std::size_t width, first_gamma, first_policy, policy_count;
  std::vector<std::string> gamma_names, policy_names;
  std::vector<long> policy_of_group;  // each trace group's target policy (its column after first_policy), or -1
  mutable std::mutex busy;

  bool off_policy() const { return policy_count > 0; }
  std::size_t behaviour_column() const { return first_policy + policy_count; }

  /// Rows of width values as a private copy, each checked as a step would find it: finite, within the
  /// learner's precision, every gamma column in [0, 1], and (for a step, off-policy) every pi in [0, 1] and
  /// mu in (0, 1]. So a batch runs whole or not at all (only a divergence, reported after the step that
  /// diverged, can stop one).
  py::array_t<double, py::array::c_style> checked_rows(const py::handle& x, bool batch, bool steps) const {
    auto a = batch ? as_private_array<double>(x, "rows", {-1, static_cast<long>(width)})
                   : as_private_array<double>(x, "row", {static_cast<long>(width)});
    const std::size_t rows = batch ? static_cast<std::size_t>(a.shape(0)) : 1;
    require_finite(a.data(), rows, width, batch ? "rows" : "row");
    for (std::size_t t = 0; t < rows; ++t)
      for (std::size_t c = 0; c < width; ++c) {
        const double v = a.data()[t * width + c];
        detail::require(std::isfinite(static_cast<Scalar>(v)), "row ", t, " column ", c, " is ", v,
                        ", too large for float32");
        if (c >= first_gamma && c < first_policy)
          detail::require(v >= 0.0 && v <= 1.0, "gamma function '", gamma_names[c - first_gamma], "' is ", v,
                          " at row ", t, "; it must be in [0, 1]");
        if (!steps || !off_policy()) continue;
        if (c >= first_policy && c < behaviour_column())
          detail::require(v >= 0.0 && v <= 1.0, "target policy '", policy_names[c - first_policy], "' is ", v,
                          " at step ", t, "; a probability must be in [0, 1]");
        if (c == behaviour_column())
          detail::require(v > 0.0 && v <= 1.0, "the behaviour's probability is ", v, " at step ", t,
                          "; it must be in (0, 1] (the behaviour took that action)");
      }
    if (steps && off_policy()) require_rhos_fit<Scalar>(a.data(), rows, width, first_policy, policy_names, "step");
    return a;
  }

  /// rho_t of every trace group from a checked row's pi and mu (1 for the on-policy groups).
  void rhos_of(const double* row, vector& rhos) const {
    rhos.resize(static_cast<Eigen::Index>(policy_of_group.size()));
    for (std::size_t g = 0; g < policy_of_group.size(); ++g) {
      const long k = policy_of_group[g];
      rhos[static_cast<Eigen::Index>(g)] =
          k < 0 ? Scalar(1) : static_cast<Scalar>(row[first_policy + static_cast<std::size_t>(k)] / row[behaviour_column()]);
    }
  }

  /// One step to a checked row (without the GIL, with the lock held).
  void step_to(const double* row, vector& rhos) {
    const Eigen::Map<const Eigen::VectorXd> x(row, static_cast<Eigen::Index>(width));
    if (!off_policy()) return p.step(x);
    rhos_of(row, rhos);
    p.step_with_rhos(x, rhos);
  }

  void start(const py::handle& x) {
    auto a = checked_rows(x, false, false);
    without_gil(busy, [&] { p.start(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0))); });
  }
  void step(const py::handle& x) {
    auto a = checked_rows(x, false, true);
    vector rhos;
    without_gil(busy, [&] { step_to(a.data(), rhos); });
  }

  /// One step per row of a T x width batch, in C++ without the GIL; the predictions (and TD errors) of the
  /// recorded GVFs after each.
  py::object run(const py::handle& rows, const py::object& record, bool td_errors) {
    auto a = checked_rows(rows, true, true);
    const auto steps = static_cast<std::size_t>(a.shape(0));
    const std::size_t gvfs = without_gil(busy, [&] { return p.learner().size(); });  // fixed when made
    run_record<Scalar> result(record, gvfs, steps, td_errors);
    signal_check signals;
    const std::size_t applied = without_gil(busy, [&] {
      require(p.started(), "Pipeline.run: call start(x_0) with the first observation first");
      vector rhos;
      for (std::size_t t = 0; t < steps; ++t) {
        if (signals.stop()) return t;
        step_to(a.data() + t * width, rhos);
        result.store(t, p.learner());
      }
      return steps;
    });
    result.raise_if_stopped(signals, applied);
    return result.result();
  }
};

/// Binds py_pipeline<Scalar, Learner> as `name`.
template <class Scalar, class Learner>
void bind_pipeline_type(py::module_& m, const char* name) {
  using P = py_pipeline<Scalar, Learner>;
  auto cls = py::class_<P>(m, name, "The C++ part of nexting.Pipeline; use that class.");
  cls.def("_start", &P::start, py::arg("row"))
      .def("_step", &P::step, py::arg("row"))
      .def("_run", &P::run, py::arg("rows"), py::arg("record"), py::arg("td_errors"))
      .def("reset", [](P& p) { without_gil(p.busy, [&] { p.p.reset(); }); },
           "Zero weights and traces and no current observation: start() comes next.")
      .def_property_readonly("predictions", [](const P& p) { return array_of(without_gil(p.busy, [&] { return typename P::vector(p.p.predictions()); })); },
                             "v_{t+1} of every GVF after the last step (a copy).")
      .def_property_readonly("td_errors", [](const P& p) { return array_of(without_gil(p.busy, [&] { return typename P::vector(p.p.learner().td_errors()); })); },
                             "delta_t of every GVF at the last step (a copy).")
      .def_property_readonly("cumulants", [](const P& p) { return array_of(without_gil(p.busy, [&] { return typename P::vector(p.p.cumulants()); })); },
                             "r_{t+1} of every GVF at the last step (a copy).")
      .def_property_readonly("rhos", [](const P& p) { return array_of(without_gil(p.busy, [&] { return typename P::vector(p.p.rhos()); })); },
                             "rho_t of every trace group at the last step (1 on-policy; a copy).")
      .def_property_readonly("features", [](const P& p) { return array_of(without_gil(p.busy, [&] { return p.p.features().active(); })); },
                             "The active features of the current observation's phi (a copy).")
      .def_property_readonly("scaled", [](const P& p) { return array_of(without_gil(p.busy, [&] { return Eigen::VectorXd(p.p.scaled()); })); },
                             "The current observation as the coder scaled it to [0, 1], NaN past the coder's inputs (a copy).")
      .def_property_readonly("clamp_counts", [](const P& p) { return array_of(without_gil(p.busy, [&] { return p.p.coder().clamp_counts(); })); },
                             "How often each tiled input was outside its range and clamped (a copy).")
      .def_property_readonly("steps", [](const P& p) { return without_gil(p.busy, [&] { return p.p.steps(); }); },
                             "Steps learned since construction or reset.")
      .def_property_readonly("started", [](const P& p) { return without_gil(p.busy, [&] { return p.p.started(); }); })
      .def_property_readonly("size", [](const P& p) { return without_gil(p.busy, [&] { return p.p.learner().size(); }); },
                             "P, the number of GVFs.")
      .def_property_readonly("dimension", [](const P& p) { return without_gil(p.busy, [&] { return p.p.coder().dimension(); }); },
                             "n, the features of phi.")
      .def_property_readonly("width", [](const P& p) { return p.width; }, "The values of one observation row.")
      .def("weights", [](const P& p, count i) {
             return array_of(without_gil(p.busy, [&] { return p.p.learner().weights(i); }));
           }, py::arg("gvf"), "theta of one GVF, n values (a copy).")
      .def("save_state", [](const P& p) { return py::bytes(without_gil(p.busy, [&] { return p.p.save_state(); })); },
           "Everything the next step depends on, as bytes (for restore_state).")
      .def("restore_state", [](P& p, const py::object& state) {
             const std::string bytes = bytes_of(state, "restore_state: state");
             without_gil(p.busy, [&] { p.p.restore_state(bytes); });
           }, py::arg("state"),
           "Restores a save_state() of a pipeline with the same coder, questions and parameters; on error "
           "(ValueError) nothing changes.");
  if constexpr (Learner::two_weight_vectors)
    cls.def("secondary_weights", [](const P& p, count i) {
          return array_of(without_gil(p.busy, [&] { return p.p.learner().secondary_weights(i); }));
        }, py::arg("gvf"), "w of one GVF, the second weight vector of GTD(lambda) and TDC, n values (a copy).");
}

/// A pipeline over a copy of the coder and of the horde's questions, learning by Learner.
template <class Scalar, class Learner>
std::unique_ptr<py_pipeline<Scalar, Learner>> make_pipeline(py_tile_coder& coder, const py_horde& horde, const Learner& params,
                                                            const bank_options& options) {
  tile_coder c = without_gil(coder.busy, [&] { return coder.coder; });
  runtime_horde q = horde.questions_copy();
  std::vector<long> policy_of_group;
  for (std::size_t g = 0; g < q.trace_groups().size(); ++g) {
    const std::string name = q.policy_of_group(g);
    long k = -1;
    for (std::size_t j = 0; j < horde.policies().size(); ++j)
      if (!name.empty() && horde.policies()[j] == name) k = static_cast<long>(j);
    policy_of_group.push_back(k);
  }
  py::gil_scoped_release release;  // the bank is allocated here: P x n weights
  return std::unique_ptr<py_pipeline<Scalar, Learner>>(new py_pipeline<Scalar, Learner>{
      typename py_pipeline<Scalar, Learner>::type(std::move(c), std::move(q), params, options), horde.width(), horde.gamma_column(),
      horde.policy_column(), horde.policies().size(), horde.gamma_functions(), horde.policies(), std::move(policy_of_group), {}});
}

/// Binds the float32 and float64 pipelines of one entry of the learner list as
/// `_Pipeline<pipeline_class>Float32/64` and their factory `_make_pipeline_<name>(coder, horde, dtype, options...)`.
template <class Entry>
void bind_pipelines_of(py::module_& m, const Entry& entry) {
  using Learner = typename Entry::type;
  const std::string suffix(entry.pipeline_class), learner_name(entry.name);
  bind_pipeline_type<float, Learner>(m, ("_Pipeline" + suffix + "Float32").c_str());
  bind_pipeline_type<double, Learner>(m, ("_Pipeline" + suffix + "Float64").c_str());
  m.def(
      ("_make_pipeline_" + learner_name).c_str(),
      [learner_name](py_tile_coder& coder, const py_horde& horde, const py::object& dtype, double alpha,
                     const std::optional<double>& beta, bool alpha_bound, double renormalise_below, double trace_floor,
                     bool follow_changes, count rebase_every, count fold_epochs) -> py::object {
        const py::dtype d = py::dtype::from_args(dtype);
        const bool single = d.kind() == 'f' && d.itemsize() == 4, twice = d.kind() == 'f' && d.itemsize() == 8;
        if (!single && !twice)
          throw py::type_error("Pipeline: dtype must be float32 or float64, got " + py::str(d).cast<std::string>());
        const learner_options o{alpha,       beta,           alpha_bound,  renormalise_below,
                                trace_floor, follow_changes, rebase_every, fold_epochs};
        const Learner params = learner_parameters<Learner>(o, "Pipeline", learner_name);
        if (single) return py::cast(make_pipeline<float>(coder, horde, params, bank_options_of(o)));
        return py::cast(make_pipeline<double>(coder, horde, params, bank_options_of(o)));
      },
      py::arg("coder"), py::arg("horde"), py::arg("dtype"), py::kw_only(), py::arg("alpha"), py::arg("beta"),
      py::arg("alpha_bound"), py::arg("renormalise_below"), py::arg("trace_floor"), py::arg("follow_changes"),
      py::arg("rebase_every"), py::arg("fold_epochs"));
}

}  // namespace nexting::python
