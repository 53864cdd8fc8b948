// nexting.Pipeline's C++ part: the library's pipeline class template instantiated with the tile coder,
// the runtime horde of horde.hpp and a learner bank, float32 or float64. It holds copies of the coder
// and the questions taken when it is made, so later changes to either do not reach it; a lock guards
// it, and batches run without the GIL on private copies of their rows.
#include <sstream>

#include "features.hpp"
#include "horde.hpp"
#include "nexting/pipeline/pipeline.hpp"

namespace nexting::python {

namespace {

template <class Scalar>
struct py_pipeline {
  using type = pipeline<tile_coder, runtime_horde, learner_bank<Scalar>>;
  type p;
  std::size_t width, first_gamma;        // the row: sensors, signals, then the gamma functions' values
  std::vector<std::string> gamma_names;
  mutable std::mutex busy;

  /// Rows of width values as a private copy, each checked as a step would find it: finite, within the
  /// learner's precision, and every gamma column in [0, 1]. So a batch runs whole or not at all (only a
  /// divergence, reported after the step that diverged, can stop one).
  py::array_t<double, py::array::c_style> checked_rows(const py::handle& x, bool batch) const {
    auto a = batch ? as_private_array<double>(x, "rows", {-1, static_cast<long>(width)})
                   : as_private_array<double>(x, "row", {static_cast<long>(width)});
    const std::size_t rows = batch ? static_cast<std::size_t>(a.shape(0)) : 1;
    require_finite(a.data(), rows, width, batch ? "rows" : "row");
    for (std::size_t t = 0; t < rows; ++t)
      for (std::size_t c = 0; c < width; ++c) {
        const double v = a.data()[t * width + c];
        detail::require(std::isfinite(static_cast<Scalar>(v)), "row ", t, " column ", c, " is ", v,
                        ", too large for float32");
        if (c >= first_gamma)
          detail::require(v >= 0.0 && v <= 1.0, "gamma function '", gamma_names[c - first_gamma], "' is ", v,
                          " at row ", t, "; it must be in [0, 1]");
      }
    return a;
  }

  void start(const py::handle& x) {
    auto a = checked_rows(x, false);
    without_gil(busy, [&] { p.start(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0))); });
  }
  void step(const py::handle& x) {
    auto a = checked_rows(x, false);
    without_gil(busy, [&] { p.step(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0))); });
  }

  /// One step per row of a T x width batch, in C++ without the GIL; the predictions (and TD errors) of the
  /// recorded GVFs after each.
  py::object run(const py::handle& rows, const py::object& record, bool td_errors) {
    auto a = checked_rows(rows, true);
    const auto steps = static_cast<std::size_t>(a.shape(0));
    const std::size_t gvfs = without_gil(busy, [&] { return p.learner().size(); });  // fixed when made
    run_record<Scalar> result(record, gvfs, steps, td_errors);
    without_gil(busy, [&] {
      require(p.started(), "Pipeline.run: call start(x_0) with the first observation first");
      for (std::size_t t = 0; t < steps; ++t) {
        p.step(Eigen::Map<const Eigen::VectorXd>(a.data() + t * width, static_cast<Eigen::Index>(width)));
        result.store(t, p.learner());
      }
    });
    return result.result();
  }
};

template <class Scalar>
void bind_pipeline_type(py::module_& m, const char* name) {
  using P = py_pipeline<Scalar>;
  py::class_<P>(m, name, "The C++ part of nexting.Pipeline; use that class.")
      .def("_start", &P::start, py::arg("row"))
      .def("_step", &P::step, py::arg("row"))
      .def("_run", &P::run, py::arg("rows"), py::arg("record"), py::arg("td_errors"))
      .def("reset", [](P& p) { without_gil(p.busy, [&] { p.p.reset(); }); },
           "Zero weights and traces and no current observation: start() comes next.")
      .def_property_readonly("predictions", [](const P& p) { return array_of(without_gil(p.busy, [&] { return typename P::type::vector(p.p.predictions()); })); },
                             "v_{t+1} of every GVF after the last step (a copy).")
      .def_property_readonly("cumulants", [](const P& p) { return array_of(without_gil(p.busy, [&] { return typename P::type::vector(p.p.cumulants()); })); },
                             "r_{t+1} of every GVF at the last step (a copy).")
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
      .def("restore_state", [](P& p, const py::bytes& state) {
             std::string bytes = state;
             without_gil(p.busy, [&] { p.p.restore_state(bytes); });
           }, py::arg("state"),
           "Restores a save_state() of a pipeline with the same coder, questions and parameters; on error "
           "(ValueError) nothing changes.");
}

template <class Scalar>
std::unique_ptr<py_pipeline<Scalar>> make_pipeline(py_tile_coder& coder, const py_horde& horde, const td_lambda& params) {
  tile_coder c = without_gil(coder.busy, [&] { return coder.coder; });
  detail::require(horde.policies().empty(), "Pipeline: the horde declares target policies, which a Pipeline does not "
                  "take yet; learn it with Horde.run(bank, sensors, phis, policies=..., behaviour=...)");
  runtime_horde q = horde.questions_copy();
  const std::size_t width = horde.width(), first_gamma = horde.sensor_count() + horde.signals().size();
  std::vector<std::string> names = horde.gamma_functions();
  py::gil_scoped_release release;  // the bank is allocated here: P x n weights
  return std::unique_ptr<py_pipeline<Scalar>>(new py_pipeline<Scalar>{
      typename py_pipeline<Scalar>::type(std::move(c), std::move(q), params), width, first_gamma, std::move(names), {}});
}

}  // namespace

void bind_pipeline(py::module_& m) {
  bind_pipeline_type<float>(m, "_PipelineFloat32");
  bind_pipeline_type<double>(m, "_PipelineFloat64");
  m.def(
      "_make_pipeline",
      [](py_tile_coder& coder, const py_horde& horde, const py::object& dtype, double alpha, double renormalise_below,
         double trace_floor) -> py::object {
        td_lambda params;
        params.alpha = alpha;
        params.renormalise_below = renormalise_below;
        params.trace_floor = trace_floor;
        const py::dtype d = py::dtype::from_args(dtype);
        if (d.kind() == 'f' && d.itemsize() == 4) return py::cast(make_pipeline<float>(coder, horde, params));
        if (d.kind() == 'f' && d.itemsize() == 8) return py::cast(make_pipeline<double>(coder, horde, params));
        throw py::type_error("Pipeline: dtype must be float32 or float64, got " + py::str(d).cast<std::string>());
      },
      py::arg("coder"), py::arg("horde"), py::arg("dtype"), py::arg("alpha"), py::arg("renormalise_below"),
      py::arg("trace_floor"));
}

}  // namespace nexting::python
