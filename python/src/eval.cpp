// Offline evaluation: returns (equation 1 and section 6), the least-squares optimum and online learning
// curves, over numpy tables (row t = step t).
#include <sstream>

#include "common.hpp"
#include "nexting/eval/learning_curve.hpp"
#include "nexting/eval/offline_optimum.hpp"
#include "nexting/eval/returns.hpp"

namespace nexting::python {

namespace {

using row_map = Eigen::Map<const eval::row_matrix<double>>;

py::dict compute(const py::handle& cumulants, const py::handle& gammas, const py::object& group_of, double tolerance) {
  // Private copies: checked, then read again without the GIL.
  auto c = as_private_array<double>(cumulants, "cumulants", {-1, -1});
  const row_map r(c.data(), c.shape(0), c.shape(1));
  auto g = private_copy(gammas, as_array<double>(gammas, "gammas"));
  eval::return_options options;
  options.relative_tolerance = tolerance;
  std::vector<std::size_t> groups;
  if (!group_of.is_none()) {
    const std::size_t sequences = g.ndim() == 2 ? static_cast<std::size_t>(g.shape(1)) : 0;
    groups = indices_from(group_of, "returns: group_of", sequences, "gamma sequences (columns of gammas)");
  }
  eval::return_table<double> table;
  {
    py::gil_scoped_release release;
    if (g.ndim() == 1) {
      detail::require(group_of.is_none(), "returns: group_of goes with a T x G table of gammas, not constant ones");
      table = eval::compute_returns<double>(r, std::vector<double>(g.data(), g.data() + g.size()), options);
    } else {
      detail::require(g.ndim() == 2, "returns: gammas must be P constants or a T x G table, got ", g.ndim(),
                      " dimensions");
      const row_map gt(g.data(), g.shape(0), g.shape(1));
      if (group_of.is_none())
        table = eval::compute_returns_per_gvf<double>(r, gt, options);
      else
        table = eval::compute_returns<double>(r, gt, groups, options);
    }
  }
  py::dict d;
  d["values"] = rows_of(table.values);
  d["defined_until"] = array_of(table.tails.defined_until);
  d["bound"] = array_of(table.tails.bound);
  d["tolerance"] = array_of(table.tails.tolerance);
  d["defined_steps"] = eval::defined_steps(table.tails);
  return d;
}

struct py_optimum {
  eval::offline_accumulator accumulator;
  sparse_features phi;
  std::mutex busy;
  py_optimum(std::size_t n, std::size_t p) : accumulator(n, p), phi(n) {}
};

using solution = eval::offline_solution<double>;

eval::offline_method method_of(const std::string& name) {
  if (name == "ridge_cholesky") return eval::offline_method::ridge_cholesky;
  if (name == "min_norm") return eval::offline_method::min_norm;
  detail::fail("offline optimum: method must be 'ridge_cholesky' or 'min_norm', got '", name, "'");
}

using curve_type = eval::learning_curve<double>;

/// learning_curve<double> and a lock.
struct py_curve {
  curve_type curve;
  std::mutex busy;
  explicit py_curve(curve_type c) : curve(std::move(c)) {}

  /// A copy of one windows x P result, taken under the lock.
  Eigen::MatrixXd copy_of(curve_type::matrix_view (curve_type::*result)() const) {
    return without_gil(busy, [&] { return Eigen::MatrixXd((curve.*result)()); });
  }
};

}  // namespace

void bind_eval(py::module_& m) {
  m.def("_returns", &compute, py::arg("cumulants"), py::arg("gammas"), py::arg("group_of"), py::arg("tolerance"));

  py::class_<solution>(m, "OfflineSolution", "The least-squares weights theta* of every GVF, and predictions with them.")
      .def_property_readonly(
          "weights",
          [](py::object self) {
            const solution& s = self.cast<const solution&>();
            // n x P, column-major in C++: a Fortran-ordered view, kept alive by the solution.
            return view_of(self, s.weights.data(), {s.weights.rows(), s.weights.cols()},
                           {static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double) * s.weights.rows())},
                           false);
          },
          "n x P read-only view: column i is theta*^i.")
      .def_property_readonly("method", [](const solution& s) {
        return s.method == eval::offline_method::min_norm ? "min_norm" : "ridge_cholesky";
      }, "'ridge_cholesky' or 'min_norm'.")
      .def_readonly("ridge", &solution::ridge, "epsilon, the ridge added to the diagonal of Phi'Phi (0 for min_norm).")
      .def_readonly("rank", &solution::rank, "The numerical rank found by min_norm; n for ridge_cholesky.")
      .def_readonly("steps", &solution::steps, "N, the steps fitted.")
      .def(
          "predict",
          [](const solution& s, const py::handle& phis) -> py::array {
            index_array rows(phis, "phis");
            sparse_features phi(s.feature_dimension());
            const std::size_t p = s.gvf_count();
            py::array_t<double> out(rows.ndim() == 1 ? std::vector<py::ssize_t>{static_cast<py::ssize_t>(p)}
                                                     : std::vector<py::ssize_t>{static_cast<py::ssize_t>(rows.rows()), static_cast<py::ssize_t>(p)});
            Eigen::VectorXd v(static_cast<Eigen::Index>(p));
            for (std::size_t t = 0; t < rows.rows(); ++t) {
              rows.row(t, phi);
              s.predict(phi, v);
              std::copy(v.data(), v.data() + v.size(), out.mutable_data() + t * p);
            }
            return std::move(out);
          },
          py::arg("phis"), "phi' theta* of every GVF: P values for one phi, T x P for a T x k batch.")
      .def("__repr__", [](const solution& s) {
        std::ostringstream out;
        out << "OfflineSolution(features=" << s.feature_dimension() << ", gvfs=" << s.gvf_count()
            << ", steps=" << s.steps << ", ridge=" << s.ridge << ")";
        return out.str();
      });

  py::class_<py_optimum>(m, "OfflineOptimum",
                         "Accumulates Phi'Phi and Phi'G over a recorded run, step by step, and solves for the "
                         "least-squares weights theta* = argmin sum_t (phi_t' theta - G_t)^2 of every GVF.")
      .def(py::init([](count n, count p) { return std::make_unique<py_optimum>(n, p); }), py::arg("feature_dimension"),
           py::arg("gvf_count"))
      .def(
          "add",
          [](py_optimum& o, const py::handle& phis, const py::handle& returns) {
            // Private copies: checked whole, then read again without the GIL.
            index_array rows(phis, "phis", true);
            const std::size_t p = o.accumulator.gvf_count();
            const auto g = private_copy(returns, as_array<double>(returns, "returns"));
            if (rows.ndim() == 2)
              require_shape(g, "returns", {static_cast<long>(rows.rows()), static_cast<long>(p)});
            else
              require_shape(g, "returns", {static_cast<long>(p)});
            require_finite(g.data(), rows.rows(), p, "returns");
            without_gil(o.busy, [&] {
              for (std::size_t t = 0; t < rows.rows(); ++t) rows.row(t, o.phi);  // all checked first
              for (std::size_t t = 0; t < rows.rows(); ++t) {
                rows.row(t, o.phi);
                o.accumulator.add(o.phi, Eigen::Map<const Eigen::VectorXd>(g.data() + t * p, static_cast<Eigen::Index>(p)));
              }
            });
          },
          py::arg("phis"), py::arg("returns"),
          "Adds one step (phi: k indices, returns: P values) or a batch (T x k, T x P). Add only steps whose "
          "returns are all defined (ReturnTable.defined_steps). Checked first: on error nothing is added.")
      .def(
          "solve",
          [](py_optimum& o, const std::string& method, double relative_ridge) {
            eval::offline_options options;
            options.method = method_of(method);
            options.relative_ridge = relative_ridge;
            return without_gil(o.busy, [&] { return o.accumulator.solve<double>(options); });
          },
          py::arg("method") = "ridge_cholesky", py::arg("relative_ridge") = 1e-6,
          "theta* from the steps added so far, without the GIL. ridge_cholesky (default): (Phi'Phi + eps I) "
          "theta = Phi'G with eps = relative_ridge x trace(Phi'Phi)/n; min_norm: the minimum-norm solution (small n).")
      .def(
          "training_rmse",
          [](py_optimum& o, const solution& s) {
            const Eigen::VectorXd e = without_gil(o.busy, [&] { return o.accumulator.training_rmse(s); });
            return array_of(e);
          },
          py::arg("solution"), "sqrt(sum_t (phi_t' theta^i - G^i_t)^2 / N) of every GVF, from the statistics.")
      .def_property(
          "threads", [](py_optimum& o) { return without_gil(o.busy, [&] { return o.accumulator.threads(); }); },
          py::cpp_function([](py_optimum& o, count t) { without_gil(o.busy, [&] { o.accumulator.set_threads(t); }); },
                           py::arg("self"), py::arg("threads")),
          "Threads for adding batches and solving (1 to 256 with OpenMP).")
      .def_property_readonly("steps", [](py_optimum& o) { return without_gil(o.busy, [&] { return o.accumulator.steps(); }); },
                             "N, the steps added.")
      .def_property_readonly("feature_dimension", [](const py_optimum& o) { return o.accumulator.feature_dimension(); },
                             "n, the number of features.")
      .def_property_readonly("gvf_count", [](const py_optimum& o) { return o.accumulator.gvf_count(); },
                             "P, the number of GVFs.")
      .def(
          "reset",
          [](py_optimum& o) { without_gil(o.busy, [&] { o.accumulator.reset(); }); },
          "Empties the statistics, as at construction.")
      .def("__repr__", [](py_optimum& o) {
        std::ostringstream out;
        out << "OfflineOptimum(features=" << o.accumulator.feature_dimension() << ", gvfs=" << o.accumulator.gvf_count()
            << ", steps=" << without_gil(o.busy, [&] { return o.accumulator.steps(); }) << ")";
        return out.str();
      });

  py::class_<eval::discount>(m, "Discount",
                             "The gamma of a set of GVFs for a learning curve: a constant in [0, 1), or a "
                             "state-dependent gamma that never exceeds `bound` < 1.")
      .def_static("constant", [](double gamma) { auto d = eval::discount::constant(gamma); d.validate(); return d; },
                  py::arg("gamma"))
      .def_static("state_dependent", [](double bound) { auto d = eval::discount::state_dependent(bound); d.validate(); return d; },
                  py::arg("bound"))
      .def_readonly("gamma", &eval::discount::constant_gamma, "The constant gamma, or None.")
      .def_readonly("bound", &eval::discount::bound, "The largest value gamma takes (the constant itself if constant).")
      .def("__eq__", [](const eval::discount& a, const eval::discount& b) { return a == b; }, py::is_operator())
      .def("__repr__", [](const eval::discount& d) {
        std::ostringstream out;
        if (d.constant_gamma)
          out << "Discount.constant(" << *d.constant_gamma << ")";
        else
          out << "Discount.state_dependent(" << d.bound << ")";
        return out.str();
      });
  m.def("discounts_for", &eval::discounts_for, py::arg("groups"), py::arg("state_dependent_bound"),
        "One Discount per trace group, in order: its constant gamma, or state_dependent(bound).");

  py::class_<py_curve>(m, "LearningCurve",
                       "Online learning curves, as Horde's verifier computes them: each prediction v_t waits until "
                       "its return is known to within tolerance x the cumulant's range, then its squared error is "
                       "summed per window of `window` steps. Nothing of size T x P is stored.")
      .def(py::init([](std::vector<eval::discount> discounts, const py::object& discount_indices,
                       const py::object& ranges, count window, double tolerance) {
             const std::vector<std::size_t> discount_of =
                 indices_from(discount_indices, "LearningCurve: discount_of", discounts.size(), "discounts");
             std::vector<eval::signal_range> r;
             if (!ranges.is_none()) {
               auto a = as_array<double>(ranges, "ranges", {static_cast<long>(discount_of.size()), 2});
               for (py::ssize_t i = 0; i < a.shape(0); ++i) r.push_back({a.at(i, 0), a.at(i, 1)});
             }
             eval::learning_curve_options options;
             options.window = window;
             options.tolerance = tolerance;
             return std::make_unique<py_curve>(eval::learning_curve<double>(std::move(discounts), discount_of, r, options));
           }),
           py::arg("discounts"), py::arg("discount_of"), py::kw_only(), py::arg("ranges") = py::none(),
           py::arg("window") = 3000, py::arg("tolerance") = 1e-3,
           "discounts: Discount list; discount_of: each GVF's discount; ranges: P x 2 (low, high) cumulant ranges "
           "(default [0, 1] each).")
      .def(
          "run",
          [](py_curve& c, const py::handle& predictions, const py::handle& cumulants, const py::object& gammas) {
            const std::size_t p = c.curve.size(), d = c.curve.discount_count();
            // Private copies: checked whole, then read again without the GIL.
            const auto v = private_copy(predictions, as_array<double>(predictions, "predictions"));
            const bool batch = v.ndim() == 2;
            const long rows = batch ? static_cast<long>(v.shape(0)) : -2;
            if (batch)
              require_shape(v, "predictions", {rows, static_cast<long>(p)});
            else
              require_shape(v, "predictions", {static_cast<long>(p)});
            auto r = batch ? as_private_array<double>(cumulants, "cumulants", {rows, static_cast<long>(p)})
                           : as_private_array<double>(cumulants, "cumulants", {static_cast<long>(p)});
            const bool has_gammas = !gammas.is_none();
            py::array_t<double, py::array::c_style> g;
            if (has_gammas)
              g = batch ? as_private_array<double>(gammas, "gammas", {rows, static_cast<long>(d)})
                        : as_private_array<double>(gammas, "gammas", {static_cast<long>(d)});
            const std::size_t steps = batch ? static_cast<std::size_t>(rows) : 1;
            using map = Eigen::Map<const Eigen::VectorXd>;
            const auto at = [](const double* data, std::size_t t, std::size_t width) {
              return map(data + t * width, static_cast<Eigen::Index>(width));
            };
            without_gil(c.busy, [&] {
              // Every row is checked before the first step, so a bad row anywhere leaves the curve unchanged.
              for (std::size_t t = 0; t < steps; ++t) {
                try {
                  if (has_gammas)
                    c.curve.check(at(v.data(), t, p), at(r.data(), t, p), at(g.data(), t, d));
                  else
                    c.curve.check(at(v.data(), t, p), at(r.data(), t, p));
                } catch (const invalid_input& e) {
                  if (!batch) throw;
                  detail::fail("step ", t, ": ", e.what());
                }
              }
              for (std::size_t t = 0; t < steps; ++t) {
                if (has_gammas)
                  c.curve.step(at(v.data(), t, p), at(r.data(), t, p), at(g.data(), t, d));
                else
                  c.curve.step(at(v.data(), t, p), at(r.data(), t, p));
              }
            });
          },
          py::arg("predictions"), py::arg("cumulants"), py::arg("gammas") = py::none(),
          "One step (P predictions v_t, P cumulants r_{t+1}, and gamma_{t+1} per discount when any is "
          "state-dependent) or T steps as T x P, T x P and T x D tables. With a bank: v_t is the bank's "
          "predictions before its step t.")
      // Every accessor of mutable state takes the lock (after releasing the GIL): run() changes the curve
      // without the GIL, and a reader must never see its buffers mid-change.
      .def_property_readonly("window_count", [](py_curve& c) { return without_gil(c.busy, [&] { return c.curve.window_count(); }); },
                             "Finished windows.")
      .def_property_readonly("window_ends", [](py_curve& c) { return array_of(without_gil(c.busy, [&] { return c.curve.window_ends(); })); },
                             "(k+1) x window for each finished window k.")
      .def_property_readonly("rmse", [](py_curve& c) { return rows_of(c.copy_of(&curve_type::rmse)); },
                             "RMSE per finished window and GVF (windows x P, a copy).")
      .def_property_readonly("normalised_rmse", [](py_curve& c) { return rows_of(c.copy_of(&curve_type::normalised_rmse)); },
                             "RMSE x (1 - mean gamma) per finished window and GVF (windows x P, a copy).")
      .def_property_readonly("mean_gamma", [](py_curve& c) { return rows_of(c.copy_of(&curve_type::mean_gamma)); },
                             "The mean of gamma_{t+1} over each window's predictions, per GVF (windows x P, a copy).")
      .def(
          "final_rmse",
          [](py_curve& c, count span) {
            return array_of(without_gil(c.busy, [&] { return c.curve.final_rmse(span); }));
          },
          py::arg("span"), "The RMSE of each GVF over the last `span` steps of finished windows (a multiple of window).")
      .def(
          "final_normalised_rmse",
          [](py_curve& c, count span) {
            return array_of(without_gil(c.busy, [&] { return c.curve.final_normalised_rmse(span); }));
          },
          py::arg("span"), "final_rmse(span) x (1 - the mean gamma_{t+1} over the span), per GVF.")
      .def_property_readonly("horizons",
                             [](const py_curve& c) {
                               std::vector<std::size_t> h(c.curve.size());
                               for (std::size_t i = 0; i < h.size(); ++i) h[i] = c.curve.horizon(i);
                               return array_of(h);
                             },
                             "H_i, the cumulants each GVF's prediction waits for.")
      .def_property_readonly("steps", [](py_curve& c) { return without_gil(c.busy, [&] { return c.curve.steps(); }); },
                             "Steps since construction or reset.")
      .def_property_readonly("size", [](const py_curve& c) { return c.curve.size(); }, "P, the number of GVFs.")
      .def("__len__", [](const py_curve& c) { return c.curve.size(); })
      .def(
          "reset",
          [](py_curve& c) { without_gil(c.busy, [&] { c.curve.reset(); }); },
          "Forgets every step and every finished window.")
      .def("__repr__", [](py_curve& c) {
        return without_gil(c.busy, [&] {
          std::ostringstream out;
          out << "LearningCurve(gvfs=" << c.curve.size() << ", window=" << c.curve.options().window
              << ", steps=" << c.curve.steps() << ", windows=" << c.curve.window_count() << ")";
          return out.str();
        });
      });
}

}  // namespace nexting::python
