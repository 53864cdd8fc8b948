#pragma once
// The Python class of one learner bank: learner_bank<Scalar, Learner> with its φ buffers and lock, bound
// once per learner and precision (learn.cpp, learn_gradient.cpp).
#include <optional>
#include <sstream>
#include <string>

#include "bank.hpp"
#include "learner_options.hpp"

namespace nexting::python {

/// The first item of a pickled learner bank's state (its layout's version).
inline constexpr const char* pickle_tag = "nexting.LearnerBank/1";

/// A learner bank from its pickled state (bind_bank's __setstate__).
template <class Scalar, class Learner>
std::unique_ptr<py_bank<Scalar, Learner>> unpickle_bank(const py::tuple& t, const std::string& learner_name,
                                                        const char* name) {
  using bank_type = py_bank<Scalar, Learner>;
  detail::require(t.size() == 15 && py::isinstance<py::str>(t[0]) && t[0].cast<std::string>() == pickle_tag,
                  name, ": not a pickled learner bank of this version of nexting");
  detail::require(t[1].cast<std::string>() == learner_name, name, ": the pickled bank learns '",
                  t[1].cast<std::string>(), "', not '", learner_name, "'");
  learner_options o;
  o.alpha = t[5].cast<double>();
  o.beta = t[6].cast<std::optional<double>>();
  o.alpha_bound = t[7].cast<bool>();
  o.renormalise_below = t[8].cast<double>();
  o.trace_floor = t[9].cast<double>();
  o.follow_changes = t[10].cast<bool>();
  o.rebase_every = count{t[11].cast<std::size_t>()};
  o.fold_epochs = count{t[12].cast<std::size_t>()};
  auto groups = t[3].cast<std::vector<trace_group>>();
  const auto group_of = t[4].cast<std::vector<std::size_t>>();
  for (std::size_t g : group_of)
    detail::require(g < groups.size(), name, ": a pickled GVF names trace group ", g, " of ", groups.size());
  const auto n = t[2].cast<std::size_t>();
  const auto params = learner_parameters<Learner>(o, name, learner_name);
  const auto state = t[14].cast<std::string>();
  // The configuration against the state before the bank is made: a forged n must not allocate first.
  const bank_options options = bank_options_of(o);
  bank_type::bank_type::check_state_fits(state, n, groups, group_of, params, options);
  auto b = std::make_unique<bank_type>(typename bank_type::bank_type(n, std::move(groups), group_of, params, options));
  b->bank.restore_state(state);  // checks the rest of the state
  b->bank.set_threads(t[13].cast<std::size_t>());
  return b;
}

/// Binds learner_bank<Scalar, Learner> as `name`. learner: the name nexting.LearnerBank takes for it;
/// description: what it learns, for the docstring.
template <class Scalar, class Learner>
void bind_bank(py::module_& m, const char* name, const char* learner, const char* description) {
  using bank_type = py_bank<Scalar, Learner>;
  using vector = typename bank_type::vector;
  constexpr bool gradient = Learner::two_weight_vectors;
  const std::size_t item = sizeof(Scalar);
  const std::string learner_name = learner;

  // The batched run, with or without the TD errors (bound as run and run_with_td_errors).
  const auto run = [](bank_type& b, const py::handle& phis, const py::handle& cumulants, const py::object& gammas,
                   const py::object& rhos, const py::object& record, bool td_errors) -> py::object {
    // Private copies of the inputs: checked whole, then read without the GIL, they cannot change
    // in between (another thread writing them would make a batch fail or apply in part).
    index_array rows(phis, "phis", true);
    rows.require_ndim(2);
    detail::require(rows.rows() >= 1, "phis must have at least one row (phi_0)");
    const std::size_t steps = rows.rows() - 1, p = b.bank.size(), groups = b.bank.group_count();
    auto r = as_private_array<Scalar>(cumulants, "cumulants", {static_cast<long>(steps), static_cast<long>(p)});
    const bool has_gammas = !gammas.is_none();
    py::array_t<Scalar, py::array::c_style> g;
    if (has_gammas)
      g = as_private_array<Scalar>(gammas, "gammas", {static_cast<long>(steps), static_cast<long>(groups)});
    else
      detail::require(!b.needs_gammas(), "gammas: the bank has a trace group with a state-dependent gamma; "
                                         "pass gamma_{t+1} of every group (a T x group_count array)");
    const bool has_rhos = !rhos.is_none();
    py::array_t<Scalar, py::array::c_style> rho;
    if (has_rhos)
      rho = as_private_array<Scalar>(rhos, "rhos", {static_cast<long>(steps), static_cast<long>(groups)});
    run_record<Scalar> result(record, p, steps, td_errors);
    signal_check signals;
    const std::size_t applied = without_gil(b.busy, [&] {
      // Everything is checked before the first step, so a batch runs whole or not at all.
      for (std::size_t t = 0; t <= steps; ++t) rows.row(t, b.phi);
      for (std::size_t t = 0; t < steps; ++t)
        for (std::size_t i = 0; i < p; ++i)
          detail::require(std::isfinite(r.data()[t * p + i]), "cumulants: the cumulant of GVF ", i,
                          " at step ", t, " is not finite (", r.data()[t * p + i], ")");
      if (has_gammas) b.check_gamma_table(g.data(), steps);
      if (has_rhos) b.check_rho_table(rho.data(), steps);
      const vector constant = has_rhos && !has_gammas ? b.constant_gammas() : vector();
      return run_steps(b, rows, steps, result, signals, [&](std::size_t t) {
        const Eigen::Map<const vector> rv(r.data() + t * p, static_cast<Eigen::Index>(p));
        const auto G = static_cast<Eigen::Index>(groups);
        if (has_rhos)
          b.bank.step(b.phi, b.phi_next, rv,
                      Eigen::Map<const vector>(has_gammas ? g.data() + t * groups : constant.data(), G),
                      Eigen::Map<const vector>(rho.data() + t * groups, G));
        else if (has_gammas)
          b.bank.step(b.phi, b.phi_next, rv,
                      Eigen::Map<const vector>(g.data() + t * groups, static_cast<Eigen::Index>(groups)));
        else
          b.bank.step(b.phi, b.phi_next, rv);
      });
    });
    result.raise_if_stopped(signals, applied);
    return result.result();
  };

  auto cls = py::class_<bank_type>(m, name,
                        ("P GVFs learned in parallel by " + std::string(description) + " over n binary features, in " +
                         std::string(sizeof(Scalar) == 4 ? "float32" : "float64") +
                         ". Make one with nexting.LearnerBank(..., learner='" + learner_name +
                         "'). A step costs O(active features x P).")
                            .c_str());
  cls.def(py::init([learner_name](count n, std::vector<trace_group> groups, const py::object& group_of, double alpha,
                                  const std::optional<double>& beta, bool alpha_bound, double renormalise_below,
                                  double trace_floor, bool follow_changes, count rebase_every, count fold_epochs) {
             const std::vector<std::size_t> group_indices =
                 indices_from(group_of, "LearnerBank: group_of", groups.size(), "trace groups");
             const learner_options o{alpha,        beta,           alpha_bound,  renormalise_below,
                                     trace_floor,  follow_changes, rebase_every, fold_epochs};
             const Learner params = learner_parameters<Learner>(o, "LearnerBank", learner_name);
             return std::make_unique<bank_type>(
                 typename bank_type::bank_type(n, std::move(groups), group_indices, params, bank_options_of(o)));
           }),
           py::arg("feature_dimension"), py::arg("groups"), py::arg("group_of"), py::kw_only(), py::arg("alpha"),
           py::arg("beta") = py::none(), py::arg("alpha_bound") = false, py::arg("renormalise_below") = 0.0,
           py::arg("trace_floor") = 1e-20, py::arg("follow_changes") = true, py::arg("rebase_every") = count{1000},
           py::arg("fold_epochs") = count{8})
      .def(
          "step",
          [](bank_type& b, const py::handle& phi, const py::handle& phi_next, const py::handle& cumulants,
             const py::object& gammas, const py::object& rhos) {
            index_array current(phi, "phi"), next(phi_next, "phi_next");
            current.require_ndim(1);
            next.require_ndim(1);
            // Private copies: the bank checks them, then reads them again, with the GIL released.
            auto r = as_private_array<Scalar>(cumulants, "cumulants", {static_cast<long>(b.bank.size())});
            const bool has_gammas = !gammas.is_none();
            py::array_t<Scalar, py::array::c_style> g;
            if (has_gammas) g = as_private_array<Scalar>(gammas, "gammas", {static_cast<long>(b.bank.group_count())});
            const bool has_rhos = !rhos.is_none();
            py::array_t<Scalar, py::array::c_style> rho;
            if (has_rhos) rho = as_private_array<Scalar>(rhos, "rhos", {static_cast<long>(b.bank.group_count())});
            without_gil(b.busy, [&] {
              // φ buffers are checked and filled first; on error the bank is untouched.
              current.row(0, b.phi);
              next.row(0, b.phi_next);
              const Eigen::Map<const vector> rv(r.data(), r.shape(0));
              if (has_rhos) {
                const vector constant = has_gammas ? vector() : b.constant_gammas();
                const Eigen::Map<const vector> gv(has_gammas ? g.data() : constant.data(), b.bank.group_count());
                b.bank.step(b.phi, b.phi_next, rv, gv, Eigen::Map<const vector>(rho.data(), rho.shape(0)));
              } else if (has_gammas)
                b.bank.step(b.phi, b.phi_next, rv, Eigen::Map<const vector>(g.data(), g.shape(0)));
              else
                b.bank.step(b.phi, b.phi_next, rv);
            });
          },
          py::arg("phi"), py::arg("phi_next"), py::arg("cumulants"), py::arg("gammas") = py::none(),
          py::arg("rhos") = py::none(),
          "One step of every GVF from phi_t to phi_{t+1} (active-index arrays) with the cumulants "
          "r_{t+1} (P values). gammas: gamma_{t+1} of every trace group (group_count values); needed when a "
          "group has a state-dependent gamma. rhos: rho_t = pi(a_t|s_t) / mu(a_t|s_t) of every trace group's "
          "target policy (group_count values, each >= 0; 0 cuts the trace); without it the step is on-policy. "
          "Raises ValueError, leaving the bank unchanged, on bad input. Runs without the GIL.")
      .def(
          "run",
          [run](bank_type& b, const py::handle& phis, const py::handle& cumulants, const py::object& gammas,
                const py::object& rhos, const py::object& record) -> py::array {
            return run(b, phis, cumulants, gammas, rhos, record, false).template cast<py::array>();
          },
          py::arg("phis"), py::arg("cumulants"), py::arg("gammas") = py::none(), py::arg("rhos") = py::none(),
          py::kw_only(), py::arg("record") = py::none(),
          "T steps in one call, looped in C++ without the GIL. phis: (T+1) x k active indices (phi_0 ... phi_T); "
          "cumulants: T x P (row t is r_{t+1}); gammas: T x group_count (row t is gamma_{t+1}), needed for a "
          "state-dependent gamma; rhos: T x group_count (row t is rho_t of each group's target policy), "
          "off-policy. Returns the predictions after each step, T x len(record) (row t is "
          "v_{t+1} = phi_{t+1}' theta_{t+1}, as `predictions` after step t). record: the GVFs to return "
          "(default all). All input is checked before the first step: on error nothing has changed.")
      .def(
          "run_with_td_errors",
          [run](bank_type& b, const py::handle& phis, const py::handle& cumulants, const py::object& gammas,
                const py::object& rhos, const py::object& record) -> py::tuple {
            return run(b, phis, cumulants, gammas, rhos, record, true).template cast<py::tuple>();
          },
          py::arg("phis"), py::arg("cumulants"), py::arg("gammas") = py::none(), py::arg("rhos") = py::none(),
          py::kw_only(), py::arg("record") = py::none(),
          "run(), returning nexting.RunResult(predictions, td_errors): both T x len(record), row t after step t.")
      .def(
          "predict",
          [](bank_type& b, const py::handle& phi) -> py::object {
            // A private copy: every row is checked before any prediction is made, then read again without
            // the GIL into one φ (a φ per row would take T × n bits).
            index_array active(phi, "phi", true);
            const std::size_t rows = active.rows(), p = b.bank.size();
            sparse_features features(b.bank.feature_dimension());
            for (std::size_t r = 0; r < rows; ++r) active.row(r, features);
            if (active.ndim() == 1) {
              vector out(static_cast<Eigen::Index>(p));
              without_gil(b.busy, [&] { b.bank.predict(features, out); });
              return array_of(out);
            }
            py::array_t<Scalar> out({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(p)});
            Scalar* data = out.mutable_data();
            without_gil(b.busy, [&] {
              vector v(static_cast<Eigen::Index>(p));
              for (std::size_t r = 0; r < rows; ++r) {
                active.row(r, features);
                b.bank.predict(features, v);
                std::copy(v.data(), v.data() + p, data + r * p);
              }
            });
            return std::move(out);
          },
          py::arg("phi"),
          "phi' theta^i of every GVF: for one feature vector (k active indices) a new array of P values, for a "
          "T x k batch of them a new T x P array.")
      .def_property_readonly(
          "predictions",
          [item](py::object self) {
            auto& b = self.cast<bank_type&>();
            return view_of(self, b.bank.predictions().data(), {static_cast<py::ssize_t>(b.bank.size())},
                        {static_cast<py::ssize_t>(item)}, false);
          },
          "v_{t+1} = phi_{t+1}' theta_{t+1} of every GVF after the last step: a read-only view onto the bank's "
          "memory, updated in place by every step (copy it to keep a value).")
      .def_property_readonly(
          "td_errors",
          [item](py::object self) {
            auto& b = self.cast<bank_type&>();
            return view_of(self, b.bank.td_errors().data(), {static_cast<py::ssize_t>(b.bank.size())},
                        {static_cast<py::ssize_t>(item)}, false);
          },
          "delta_t of every GVF in the last step: a read-only view, updated in place by every step.")
      .def(
          "weights",
          [](bank_type& b, const py::object& gvf) -> py::array {
            const std::size_t n = b.bank.feature_dimension(), p = b.bank.size();
            if (!gvf.is_none()) {
              const std::size_t i = index_from(gvf, "weights: GVF index", p, "GVFs");
              return array_of(without_gil(b.busy, [&] { return b.bank.weights(i); }));
            }
            py::array_t<Scalar> out({static_cast<py::ssize_t>(p), static_cast<py::ssize_t>(n)});
            Scalar* rows = out.mutable_data();
            without_gil(b.busy, [&] {
              for (std::size_t i = 0; i < p; ++i) {
                const vector theta = b.bank.weights(i);
                std::copy(theta.data(), theta.data() + theta.size(), rows + i * n);
              }
            });
            return std::move(out);
          },
          py::arg("gvf") = py::none(),
          "theta^i, the n weights of GVF i (a new array); without an index, every GVF's as a new P x n array.")
      .def(
          "synchronise",
          [](bank_type& b) { without_gil(b.busy, [&] { b.bank.synchronise(); }); },
          "Folds the lazy trace terms into the stored state, so that stored_weights is theta exactly and "
          "trace(g) is e exactly, until the next step. Learning is unchanged. Costs about one dense step.")
      .def_property_readonly(
          "stored_weights",
          [item](py::object self) {
            const auto& b = self.cast<const bank_type&>();
            const auto p = static_cast<py::ssize_t>(b.bank.size());
            const auto n = static_cast<py::ssize_t>(b.bank.feature_dimension());
            return view_of(self, b.bank.stored_weights().data(), {p, n},
                        {static_cast<py::ssize_t>(item), static_cast<py::ssize_t>(item) * p}, false);
          },
          "A read-only P x n view of the stored weight matrix (Fortran order: each feature's column is "
          "contiguous). Row storage_slots[i] holds GVF i. It equals theta right after synchronise(); later "
          "steps keep part of theta in the traces and in the change-following step's offset. To change "
          "weights, use set_weights.")
      .def(
          "set_weights",
          [](bank_type& b, const py::handle& weights) {
            const std::size_t p = b.bank.size(), n = b.bank.feature_dimension();
            auto w = as_private_array<Scalar>(weights, "set_weights: weights", {static_cast<long>(p), static_cast<long>(n)});
            const Scalar* rows = w.data();
            require_finite(rows, p, n, "set_weights: weights");
            without_gil(b.busy, [&] {
              b.bank.synchronise();  // the lazy terms folded in: the stored matrix is theta
              auto& stored = b.bank.stored_weights();
              for (std::size_t i = 0; i < p; ++i)
                stored.row(static_cast<Eigen::Index>(b.bank.storage_slot(i))) =
                    Eigen::Map<const vector>(rows + i * n, static_cast<Eigen::Index>(n)).transpose();
            });
          },
          py::arg("weights"),
          "Sets theta of every GVF to weights (P x n, row i for GVF i, every value finite). The traces are "
          "kept; predictions follow at the next step.")
      .def_property_readonly(
          "storage_slots",
          [](const bank_type& b) {
            py::array_t<std::int64_t> out(static_cast<py::ssize_t>(b.bank.size()));
            for (std::size_t i = 0; i < b.bank.size(); ++i) out.mutable_data()[i] = static_cast<std::int64_t>(b.bank.storage_slot(i));
            return out;
          },
          "The row of stored_weights that holds each GVF (GVFs are stored grouped by trace).")
      .def(
          "trace",
          [](py::object self, const py::object& group) {
            auto& b = self.cast<bank_type&>();
            const std::size_t g = index_from(group, "trace: group", b.bank.group_count(), "trace groups");
            return view_of(self, b.bank.trace(g).data(), {static_cast<py::ssize_t>(b.bank.feature_dimension())},
                        {static_cast<py::ssize_t>(sizeof(double))}, false);
          },
          py::arg("group"),
          "A read-only float64 view of trace group g's stored trace z: the eligibility trace is "
          "trace_scale(g) * z, and z is e itself right after synchronise().")
      .def(
          "trace_scale",
          [](bank_type& b, const py::object& group) {
            const std::size_t g = index_from(group, "trace_scale: group", b.bank.group_count(), "trace groups");
            return without_gil(b.busy, [&] { return b.bank.trace_scale(g); });
          },
          py::arg("group"), "B, the scale of trace group g's stored trace: the eligibility trace is B * trace(g).")
      .def(
          "save_state",
          [](bank_type& b) {
            std::string state;
            without_gil(b.busy, [&] { state = b.bank.save_state(); });
            return py::bytes(state);
          },
          "Everything a step depends on, as bytes (the weights, the lazy traces, the step counter and the "
          "configuration): restore_state on a bank of the same configuration continues bit for bit.")
      .def(
          "restore_state",
          [](bank_type& b, const py::object& state) {
            const std::string bytes = bytes_of(state, "restore_state: state");
            without_gil(b.busy, [&] { b.bank.restore_state(bytes); });
          },
          py::arg("state"),
          "Restores a save_state() (bytes, bytearray, memoryview or another buffer of its bytes). Raises "
          "ValueError, leaving the bank unchanged, for bytes that are truncated, inconsistent or from a bank of "
          "another configuration, and TypeError for an object that is not bytes-like.")
      .def(py::pickle(
          // The configuration and save_state(): pickle and copy.deepcopy give a bank that continues bit for bit.
          [learner_name](bank_type& b) {
            std::string state;
            without_gil(b.busy, [&] { state = b.bank.save_state(); });
            const learner_options o = options_of(b.bank.params(), b.bank.options());
            std::vector<trace_group> groups;
            std::vector<std::size_t> group_of;
            for (std::size_t g = 0; g < b.bank.group_count(); ++g) groups.push_back(b.bank.group(g));
            for (std::size_t i = 0; i < b.bank.size(); ++i) group_of.push_back(b.bank.group_of(i));
            return py::make_tuple(pickle_tag, learner_name, b.bank.feature_dimension(), groups, group_of, o.alpha,
                                  o.beta, o.alpha_bound, o.renormalise_below, o.trace_floor, o.follow_changes,
                                  o.rebase_every.value, o.fold_epochs.value, b.bank.threads(), py::bytes(state));
          },
          [learner_name, class_name = std::string(name)](const py::tuple& t) {
            try {
              return unpickle_bank<Scalar, Learner>(t, learner_name, class_name.c_str());
            } catch (const py::cast_error&) {
              throw py::type_error(class_name + ": a pickled state whose items have the wrong types");
            }
          }))
      .def("reset", [](bank_type& b) { without_gil(b.busy, [&] { b.bank.reset(); }); },
           "Zero weights and traces, as at construction.")
      .def_property(
          "threads", [](bank_type& b) { return without_gil(b.busy, [&] { return b.bank.threads(); }); },
          py::cpp_function([](bank_type& b, count threads) { without_gil(b.busy, [&] { b.bank.set_threads(threads); }); },
                           py::arg("self"), py::arg("threads")),
          "Threads for the P-wide work of each step (1 to max_threads).")
      .def_static("max_threads", &bank_type::bank_type::max_threads,
                  "The most threads a bank accepts: 256 in a build with OpenMP, else 1.")
      .def_property_readonly("dtype", [](const bank_type&) { return dtype_of<Scalar>(); },
                             "The numpy dtype of the weights, predictions and TD errors.")
      .def_property_readonly("size", [](const bank_type& b) { return b.bank.size(); }, "P, the number of GVFs.")
      .def("__len__", [](const bank_type& b) { return b.bank.size(); })
      .def_property_readonly("feature_dimension", [](const bank_type& b) { return b.bank.feature_dimension(); },
                             "n, the number of features.")
      .def_property_readonly("group_count", [](const bank_type& b) { return b.bank.group_count(); },
                             "The number of trace groups (distinct traces).")
      .def_property_readonly("groups",
                             [](const bank_type& b) {
                               std::vector<trace_group> out;
                               for (std::size_t g = 0; g < b.bank.group_count(); ++g) out.push_back(b.bank.group(g));
                               return out;
                             },
                             "The trace groups (TraceGroup list).")
      .def_property_readonly("group_of",
                             [](const bank_type& b) {
                               py::array_t<std::int64_t> out(static_cast<py::ssize_t>(b.bank.size()));
                               for (std::size_t i = 0; i < b.bank.size(); ++i)
                                 out.mutable_data()[i] = static_cast<std::int64_t>(b.bank.group_of(i));
                               return out;
                             },
                             "The trace group of each GVF.")
      .def_property_readonly("alpha", [](const bank_type& b) { return b.bank.params().alpha; },
                             "The step size (the first, where the alpha-bound lowers it: see step_sizes).")
      .def_property_readonly("learner", [learner_name](const bank_type&) { return learner_name; },
                             "The learner, as nexting.LearnerBank names it.")
      .def_property_readonly("alpha_bound", [](const bank_type& b) { return b.bank.params().alpha_bound; },
                             "Whether each trace group's step size follows the alpha-bound (Dabney & Barto 2012).")
      .def_property_readonly(
          "step_sizes",
          [](bank_type& b) {
            py::array_t<double> out(static_cast<py::ssize_t>(b.bank.group_count()));
            without_gil(b.busy, [&] {
              for (std::size_t g = 0; g < b.bank.group_count(); ++g) out.mutable_data()[g] = b.bank.step_size(g);
            });
            return out;
          },
          "The step size of each trace group now (a new array): alpha, or less under the alpha-bound.")
      .def_property_readonly("renormalise_below", [](const bank_type& b) { return b.bank.options().renormalise_below; },
                             "The trace scale below which a trace is folded back into the weights (see the C++ "
                             "bank_options).")
      .def_property_readonly("trace_floor", [](const bank_type& b) { return b.bank.options().trace_floor; },
                             "Trace entries below this magnitude are dropped when a trace is renormalised.")
      .def_property_readonly("follow_changes", [](const bank_type& b) { return b.bank.options().follow_changes; },
                             "Whether a step touches only the weight columns of the features that change.")
      .def_property_readonly("rebase_every", [](const bank_type& b) { return b.bank.options().rebase_every; },
                             "Steps between the change-following step's rebases.")
      .def_property_readonly("fold_epochs", [](const bank_type& b) { return b.bank.options().fold_epochs; },
                             "How many ended trace epochs a feature's fold may wait for (the change-following step).")
      .def_property_readonly(
          "parked_features",
          [](bank_type& b) { return without_gil(b.busy, [&] { return b.bank.parked_features(); }); },
          "Features whose weight columns the change-following step left untouched and will not touch "
          "unless they leave phi (those of the last phi_{t+1}); 0 with follow_changes off.")
      .def_property_readonly("steps", [](bank_type& b) { return without_gil(b.busy, [&] { return b.bank.steps(); }); },
                             "Steps since construction or reset.")
      .def("__repr__", [learner_name](bank_type& b) {
        std::ostringstream out;
        out << "LearnerBank(learner=" << learner_name << ", dtype=" << (sizeof(Scalar) == 4 ? "float32" : "float64") << ", gvfs=" << b.bank.size()
            << ", features=" << b.bank.feature_dimension() << ", trace_groups=" << b.bank.group_count()
            << ", alpha=" << b.bank.params().alpha << ", steps=" << without_gil(b.busy, [&] { return b.bank.steps(); })
            << ")";
        return out.str();
      });
  if constexpr (gradient) {
    cls.def_property_readonly("beta", [](const bank_type& b) { return b.bank.params().beta; },
                              "beta, the step size of the second weight vector w.");
    cls.def(
        "secondary_weights",
        [](bank_type& b, const py::object& gvf) -> py::array {
          const std::size_t n = b.bank.feature_dimension(), p = b.bank.size();
          if (!gvf.is_none()) {
            const std::size_t i = index_from(gvf, "secondary_weights: GVF index", p, "GVFs");
            return array_of(without_gil(b.busy, [&] { return b.bank.secondary_weights(i); }));
          }
          py::array_t<Scalar> out({static_cast<py::ssize_t>(p), static_cast<py::ssize_t>(n)});
          Scalar* rows = out.mutable_data();
          without_gil(b.busy, [&] {
            for (std::size_t i = 0; i < p; ++i) {
              const vector w = b.bank.secondary_weights(i);
              std::copy(w.data(), w.data() + w.size(), rows + i * n);
            }
          });
          return std::move(out);
        },
        py::arg("gvf") = py::none(),
        "w^i, the second weight vector of GVF i (a new array); without an index, every GVF's as P x n.");
  }
}


/// The float32 and float64 banks of one entry of the learner list, as <bank_class>Float32 and Float64.
template <class Entry>
void bind_banks_of(py::module_& m, const Entry& entry) {
  using learner = typename Entry::type;
  const std::string stem(entry.bank_class), name(entry.name), description(entry.description);
  bind_bank<float, learner>(m, (stem + "Float32").c_str(), name.c_str(), description.c_str());
  bind_bank<double, learner>(m, (stem + "Float64").c_str(), name.c_str(), description.c_str());
}

}  // namespace nexting::python
