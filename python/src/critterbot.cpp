// The Critterbot adapter: sensors, normalisation, section 6's power cumulant and light γ (vectorised over
// a batch), the paper's feature targets, the .crtrlog reader and the pen simulator. The paper's layout and
// horde are assembled in nexting/critterbot.py from these and the generic classes.
#include <array>
#include <sstream>

#include "common.hpp"
#include "nexting/critterbot/adapter.hpp"
#include "nexting/critterbot/crtrlog.hpp"
#include "nexting/critterbot/pen_simulator.hpp"

namespace nexting::python {

namespace {

namespace cb = nexting::critterbot;

/// A T x 53 (or 53) float64 array in place, or converted once.
py::array_t<double, py::array::c_style> sensor_rows(const py::handle& obj, const char* what) {
  auto a = as_array<double>(obj, what);  // converted once; the shape is checked on the result
  if (a.ndim() == 1)
    require_shape(a, what, {static_cast<long>(cb::sensor_count)});
  else
    require_shape(a, what, {-1, static_cast<long>(cb::sensor_count)});
  return a;
}

std::size_t row_count(const py::array& a) { return a.ndim() == 1 ? 1 : static_cast<std::size_t>(a.shape(0)); }

/// f(observation of row t) for every row of normalised readings: a float for one row, else a T array.
template <class F>
py::object per_row(const py::handle& unit, const char* what, F f) {
  auto a = sensor_rows(unit, what);
  const std::size_t rows = row_count(a);
  require_finite(a.data(), rows, cb::sensor_count, what);
  const sparse_features none(1);
  py::array_t<double> out(static_cast<py::ssize_t>(rows));
  for (std::size_t t = 0; t < rows; ++t) {
    const Eigen::Map<const Eigen::VectorXd> row(a.data() + t * cb::sensor_count, cb::sensor_count);
    out.mutable_data()[t] = f(observation{row, none});
  }
  if (a.ndim() == 1) return py::float_(out.at(0));
  return std::move(out);
}

py::dict to_dict(const cb::crtrlog& log) {
  py::dict d;
  d["source"] = log.source;
  d["columns"] = log.columns;
  py::array_t<double> values({static_cast<py::ssize_t>(log.rows), static_cast<py::ssize_t>(log.column_count())});
  std::copy(log.values.begin(), log.values.end(), values.mutable_data());
  d["values"] = values;
  d["line_numbers"] = array_of<std::int64_t>(log.line_numbers);
  d["skipped_lines"] = log.skipped_lines;
  d["skip_reasons"] = log.skip_reasons;
  return d;
}

/// The C++ crtrlog back from the arrays of a Python CrtrLog (checked as the reader would).
cb::crtrlog from_arrays(const std::string& source, std::vector<std::string> columns, const py::handle& values,
                        const py::handle& line_numbers) {
  auto v = as_array<double>(values, "values", {-1, static_cast<long>(columns.size())});
  cb::crtrlog log;
  log.source = source;
  log.columns = std::move(columns);
  log.rows = static_cast<std::size_t>(v.shape(0));
  log.values.assign(v.data(), v.data() + v.size());
  auto lines = as_array<std::int64_t>(line_numbers, "line_numbers", {static_cast<long>(log.rows)});
  log.line_numbers.assign(lines.data(), lines.data() + lines.size());
  require_finite(v.data(), log.rows, log.columns.size(), "values");
  return log;
}

/// Every pen option by name.
py::dict options_dict(const cb::pen_options& options) {
  py::dict d;
  for (const auto& field : cb::pen_simulator::option_fields()) d[field.name] = options.*(field.member);
  return d;
}

struct py_simulator {
  cb::pen_simulator sim;
  std::mutex busy;
  py_simulator(std::uint64_t seed, const cb::pen_options& options) : sim(seed, options) {}

  /// f() with the lock held and the GIL released.
  template <class F>
  auto locked(F&& f) {
    return without_gil(busy, std::forward<F>(f));
  }
};

}  // namespace

void bind_critterbot(py::module_& m) {
  m.attr("sensor_count") = cb::sensor_count;
  py::list names, columns;
  py::array_t<double> limits({static_cast<py::ssize_t>(cb::sensor_count), py::ssize_t{2}});
  for (std::size_t i = 0; i < cb::sensor_count; ++i) {
    names.append(std::string(cb::sensors()[i].name));
    columns.append(std::string(cb::sensors()[i].log_column));
    limits.mutable_at(i, 0) = cb::sensors()[i].lo;
    limits.mutable_at(i, 1) = cb::sensors()[i].hi;
  }
  limits.attr("flags").attr("writeable") = false;
  m.attr("sensor_names") = py::tuple(names);
  m.attr("log_columns") = py::tuple(columns);
  m.attr("sensor_limits") = limits;
  py::dict groups;
  groups["IRDistance"] = py::make_tuple(cb::index::ir_distance, 10);
  groups["Light"] = py::make_tuple(cb::index::light, 4);
  groups["IRLight"] = py::make_tuple(cb::index::ir_light, 8);
  groups["Thermal"] = py::make_tuple(cb::index::thermal, 8);
  groups["RotationalVelocity"] = py::make_tuple(cb::index::rotational_velocity, 1);
  groups["Mag"] = py::make_tuple(cb::index::mag, 3);
  groups["Accel"] = py::make_tuple(cb::index::accel, 3);
  groups["MotorSpeed"] = py::make_tuple(cb::index::motor_speed, 3);
  groups["MotorVoltage"] = py::make_tuple(cb::index::motor_voltage, 3);
  groups["MotorCurrent"] = py::make_tuple(cb::index::motor_current, 3);
  groups["MotorTemperature"] = py::make_tuple(cb::index::motor_temperature, 3);
  groups["OverheatingFlag"] = py::make_tuple(cb::index::overheating_flag, 1);
  groups["LastAction"] = py::make_tuple(cb::index::last_action, 3);
  m.attr("sensor_groups") = groups;
  m.def("sensor_index", [](const std::string& name) { return cb::sensor_index(name); }, py::arg("name"),
        "The index of the sensor with this name (as in sensor_names).");

  m.attr("paper_feature_count") = cb::paper_feature_count;
  m.attr("paper_active_count") = cb::paper_active_count;
  m.attr("paper_gammas") = py::make_tuple(cb::paper_gammas[0], cb::paper_gammas[1], cb::paper_gammas[2], cb::paper_gammas[3]);
  m.attr("paper_lambda") = cb::paper_lambda;
  m.attr("paper_feature_targets") = cb::paper_feature_targets;
  m.attr("paper_gvf_count") = cb::paper_gvf_count;
  m.attr("paper_alpha") = cb::paper_td_lambda().alpha;
  m.attr("power_gvf") = cb::power_gvf;
  m.def("sensor_gvf", [](count sensor, count timescale) { return cb::sensor_gvf(sensor, timescale); },
        py::arg("sensor"), py::arg("timescale"),
        "The index of the GVF predicting sensor `sensor` at paper_gammas[timescale].");
  m.def("feature_gvf", [](count target, count timescale) { return cb::feature_gvf(target, timescale); },
        py::arg("target"), py::arg("timescale"),
        "The index of the GVF predicting the target-th chosen feature at paper_gammas[timescale].");
  m.def(
      "paper_layout", [] { return cb::paper_layout(); },
      "The paper's tile-coding table as TilingSpec over the 53 normalised sensors (n = 6065, 457 active).");
  m.def(
      "choose_feature_targets",
      [](count feature_dimension, count seed) { return array_of<std::int64_t>(cb::choose_feature_targets(feature_dimension, seed)); },
      py::arg("feature_dimension"), py::arg("seed"),
      "The 487 feature components the paper predicts, drawn from the n - 1 non-bias features with this seed.");

  m.def(
      "normalise",
      [](const py::handle& raw) {
        auto a = sensor_rows(raw, "raw");
        const std::size_t rows = row_count(a);
        for (std::size_t t = 0; t < rows; ++t)  // checked first: a bad row anywhere gives no output
          for (std::size_t i = 0; i < cb::sensor_count; ++i)
            detail::require(std::isfinite(a.data()[t * cb::sensor_count + i]), "critterbot: sensor ",
                            cb::sensors()[i].name, " is not finite (", a.data()[t * cb::sensor_count + i], ") at row ", t);
        py::array_t<double> out(a.request().shape);
        const std::vector<input_range> ranges = cb::sensor_ranges();
        std::uint64_t clamps = 0;  // the coder counts them; this view does not
        for (std::size_t t = 0; t < rows; ++t)
          for (std::size_t i = 0; i < cb::sensor_count; ++i)
            out.mutable_data()[t * cb::sensor_count + i] =
                to_unit_interval(a.data()[t * cb::sensor_count + i], ranges[i], clamps);
        return out;
      },
      py::arg("raw"),
      "Raw readings (53, or T x 53) scaled to [0, 1] from the sensor limits and clamped, exactly as the paper's "
      "tile coder scales them: the values its sensor questions predict. A new array of the same shape.");

  m.def(
      "measure_ranges",
      [](const py::handle& raw) {
        auto a = sensor_rows(raw, "raw");
        const std::size_t rows = row_count(a);
        detail::require(rows > 0, "measure_ranges: raw has no rows");
        const cb::measured_ranges measured = cb::measure_ranges(  // quick: with the GIL, on the caller's array
            Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                a.data(), static_cast<Eigen::Index>(rows), cb::sensor_count));
        py::array_t<double> ranges({static_cast<py::ssize_t>(cb::sensor_count), py::ssize_t{2}});
        py::array_t<bool> from(static_cast<py::ssize_t>(cb::sensor_count));
        for (std::size_t i = 0; i < cb::sensor_count; ++i) {
          ranges.mutable_at(i, 0) = measured.ranges[i].lo;
          ranges.mutable_at(i, 1) = measured.ranges[i].hi;
          from.mutable_at(i) = measured.measured_from[i];
        }
        return py::make_tuple(ranges, from);
      },
      py::arg("raw"),
      "Input ranges measured from raw readings (T x 53: a log, a calibration run), as RLPark's extractRanges: each "
      "sensor's [min, max] over its finite readings, or its limits when it never changes there. Returns (ranges, "
      "measured): a 53 x 2 array for tile_coder(seed, ranges) and which sensors were measured.");

  py::class_<cb::missing_values>(m, "MissingValues",
                                 "What to do with NaN or infinite raw readings: policy 'error' (raise, naming the "
                                 "sensor and the step) or 'hold' (keep the sensor's last finite reading, and count it).")
      .def(py::init([](const std::string& policy) {
             detail::require(policy == "error" || policy == "hold", "MissingValues: policy must be 'error' or 'hold', got '",
                             policy, "'");
             return cb::missing_values(policy == "hold" ? cb::missing_policy::hold : cb::missing_policy::error);
           }),
           py::arg("policy") = "error")
      .def(
          "apply",
          [](cb::missing_values& mv, const py::handle& raw, count first_step) {
            auto a = sensor_rows(raw, "raw");
            const std::size_t rows = row_count(a);
            py::array_t<double> out(a.request().shape);
            std::copy(a.data(), a.data() + a.size(), out.mutable_data());
            cb::missing_values work = mv;  // on a copy: a bad row anywhere leaves the counts unchanged
            for (std::size_t t = 0; t < rows; ++t)
              work.apply(Eigen::Map<Eigen::VectorXd>(out.mutable_data() + t * cb::sensor_count, cb::sensor_count),
                         first_step + t);
            mv = std::move(work);
            return out;
          },
          py::arg("raw"), py::arg("first_step") = 0,
          "The readings (53, or T x 53, row t being step first_step + t) with the policy applied: a new array.")
      .def_property_readonly("held_counts", [](const cb::missing_values& mv) { return array_of<std::int64_t>(mv.held_counts()); },
                             "Per sensor, how many readings were held.")
      .def_property_readonly("policy", [](const cb::missing_values& mv) {
        return mv.policy() == cb::missing_policy::hold ? "hold" : "error";
      }, "'error' or 'hold'.");

  m.def(
      "motor_power", [](const py::handle& unit) { return per_row(unit, "unit", cb::motor_power{}); }, py::arg("unit"),
      "Section 6's cumulant, the wheels' power sum_i |MotorVoltage_i| x MotorCurrent_i in units of one motor's "
      "maximum, from normalised readings (53 -> float, T x 53 -> T values).");
  m.def(
      "light_saturation_gamma", [](const py::handle& unit) { return per_row(unit, "unit", cb::light_saturation_gamma{}); },
      py::arg("unit"),
      "Section 6's gamma: 0.1 when a light sensor is saturated (normalised >= 0.99), else 0.95 (53 -> float, "
      "T x 53 -> T values).");

  m.def(
      "_read_crtrlog",
      [](const std::string& path, bool skip_malformed, count max_skip_reasons) {
        cb::crtrlog_options options;
        options.skip_malformed = skip_malformed;
        options.max_skip_reasons = max_skip_reasons;
        cb::crtrlog log;
        {
          py::gil_scoped_release release;
          log = cb::read_crtrlog(path, options);
        }
        return to_dict(log);
      },
      py::arg("path"), py::arg("skip_malformed"), py::arg("max_skip_reasons"));
  m.def(
      "_to_sensors",
      [](const std::string& source, std::vector<std::string> columns, const py::handle& values,
         const py::handle& line_numbers) {
        const cb::sensor_log s = cb::to_sensors(from_arrays(source, std::move(columns), values, line_numbers));
        py::dict d;
        d["times"] = array_of(s.times);
        d["values"] = rows_of(s.values);
        d["missing"] = array_of<std::int64_t>(s.missing);
        d["line_numbers"] = array_of<std::int64_t>(s.line_numbers);
        return d;
      },
      py::arg("source"), py::arg("columns"), py::arg("values"), py::arg("line_numbers"));
  m.def(
      "_resample_10hz",
      [](const std::string& source, const py::handle& times, const py::handle& values, const py::handle& line_numbers,
         const std::string& long_gaps, double max_gap_ms) {
        detail::require(long_gaps == "error" || long_gaps == "hold", "resample_10hz: long_gaps must be 'error' or 'hold', got '",
                        long_gaps, "'");
        auto t = as_array<double>(times, "times", {-1});
        auto v = as_array<double>(values, "values", {t.shape(0), static_cast<long>(cb::sensor_count)});
        cb::sensor_log log;
        log.source = source;
        log.times = Eigen::Map<const Eigen::VectorXd>(t.data(), t.shape(0));
        log.values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            v.data(), v.shape(0), v.shape(1));
        if (!line_numbers.is_none() && py::len(line_numbers) > 0) {  // none or empty: rows are named by index
          auto lines = as_array<std::int64_t>(line_numbers, "line_numbers", {t.shape(0)});
          log.line_numbers.assign(lines.data(), lines.data() + lines.size());
        }
        cb::resample_options options;
        options.long_gaps = long_gaps == "hold" ? cb::long_gap_policy::hold : cb::long_gap_policy::error;
        options.max_gap_ms = max_gap_ms;
        const cb::resampled_log r = cb::resample_10hz(log, options);
        py::dict d;
        d["times"] = array_of(r.times);
        d["values"] = rows_of(r.values);
        d["held"] = array_of<std::int64_t>(r.held);
        d["empty_bins"] = r.empty_bins;
        d["long_gaps"] = r.long_gaps;
        d["cut_ms"] = r.cut_ms;
        return d;
      },
      py::arg("source"), py::arg("times"), py::arg("values"), py::arg("line_numbers") = py::none(),
      py::arg("long_gaps") = "error", py::arg("max_gap_ms") = 1000.0);

  py::class_<py_simulator>(m, "PenSimulator",
                           "The synthetic pen: a Critterbot following the walls of a 2 m pen with a lamp, under the "
                           "paper's wall-following policy, giving the 53 raw sensor readings every 100 ms.")
      .def(py::init([](count seed, const py::dict& options) {
             cb::pen_options o;
             for (const auto& item : options) {
               const std::string name = py::str(item.first);
               bool found = false;
               for (const auto& field : cb::pen_simulator::option_fields())
                 if (name == field.name) {
                   if (!py::isinstance<py::float_>(item.second) && !py::isinstance<py::int_>(item.second))
                     throw py::type_error("PenSimulator: option '" + name + "' must be a number");
                   o.*(field.member) = item.second.cast<double>();
                   found = true;
                 }
               detail::require(found, "PenSimulator: there is no option named '", name, "'");
             }
             return std::make_unique<py_simulator>(seed, o);
           }),
           py::arg("seed") = 0, py::arg("options") = py::dict(),
           "seed: the random generator. options: a dict overriding any of PenSimulator.default_options().")
      .def_static(
          "default_options",
          [] { return options_dict(cb::pen_options{}); },
          "Every option and its default (lengths in m, times in s, sensor values in raw units).")
      .def_property_readonly("options",
                             [](const py_simulator& s) { return options_dict(s.sim.options()); },
                             "This simulator's options (a new dict).")
      .def(
          "step",
          [](py_simulator& s, const py::object& action) {
            if (action.is_none()) return array_of(s.locked([&] { return Eigen::VectorXd(s.sim.step()); }));
            const auto kind = static_cast<cb::pen_action>(
                index_from(action, "PenSimulator.step: action", cb::pen_simulator::action_count, "actions"));
            return array_of(s.locked([&] { return Eigen::VectorXd(s.sim.step(kind)); }));
          },
          py::arg("action") = py::none(),
          "Advances 100 ms and returns the new raw sensor vector (53 values, a new array). action: take this "
          "action (an index of PenSimulator.action_names) instead of the behaviour's choice, as a target "
          "policy's roll-out does.")
      .def_static(
          "action_names",
          [] {
            return std::vector<std::string>{"stop", "forward", "slide_left", "slide_right", "backup_turn_left",
                                            "backup_turn_right", "turn_left", "turn_right"};
          },
          "The actions, in the order of their indices.")
      .def(
          "behaviour_probabilities",
          [](py_simulator& s) {
            std::vector<double> mu(cb::pen_simulator::action_count);
            s.locked([&] {
              for (std::size_t a = 0; a < mu.size(); ++a) mu[a] = s.sim.behaviour_probability(static_cast<cb::pen_action>(a));
            });
            return array_of(mu);
          },
          "mu(a|s) of each action at the coming step (8 values summing to 1): stop for certain while the "
          "motors cool, otherwise the wall-following rule's action with 1 - p and each moving action with p/7.")
      .def_property_readonly(
          "action_index", [](py_simulator& s) { return s.locked([&] { return static_cast<int>(s.sim.action_kind()); }); },
          "The index of the action the latest step took (see action_names).")
      .def(
          "reseed", [](py_simulator& s, count seed) { s.locked([&] { s.sim.reseed(seed); }); }, py::arg("seed"),
          "Restarts the random numbers from seed, keeping the state: a copy (restore_state of save_state) then "
          "continues from the same state with fresh noise.")
      .def(
          "run",
          [](py_simulator& s, count steps, bool behaviour) -> py::tuple {
            py::array_t<double> sensors({static_cast<py::ssize_t>(steps), static_cast<py::ssize_t>(cb::sensor_count)});
            py::array_t<double> actions({static_cast<py::ssize_t>(steps), py::ssize_t{3}});
            py::array_t<std::int64_t> taken(static_cast<py::ssize_t>(behaviour ? steps : 0));
            py::array_t<double> mu(static_cast<py::ssize_t>(behaviour ? steps : 0));
            double* x = sensors.mutable_data();
            double* a = actions.mutable_data();
            std::int64_t* k = taken.mutable_data();
            double* m = mu.mutable_data();
            signal_check signals;
            const std::size_t applied = without_gil(s.busy, [&] {
              std::array<double, cb::pen_simulator::action_count> before{};
              for (std::size_t t = 0; t < steps; ++t) {
                if (signals.stop()) return t;
                if (behaviour)
                  for (std::size_t b = 0; b < before.size(); ++b)
                    before[b] = s.sim.behaviour_probability(static_cast<cb::pen_action>(b));
                const Eigen::VectorXd& raw = s.sim.step();
                std::copy(raw.data(), raw.data() + raw.size(), x + t * cb::sensor_count);
                const Eigen::Vector3d action = s.sim.action();
                std::copy(action.data(), action.data() + 3, a + t * 3);
                if (behaviour) {
                  k[t] = static_cast<std::int64_t>(s.sim.action_kind());
                  m[t] = before[static_cast<std::size_t>(k[t])];
                }
              }
              return static_cast<std::size_t>(steps);
            });
            const py::tuple out = behaviour ? py::tuple(py::make_tuple(sensors, actions, taken, mu))
                                            : py::tuple(py::make_tuple(sensors, actions));
            if (signals.stopped()) {  // the simulator is at step `applied`: what run returns of those steps
              const py::slice first(0, static_cast<py::ssize_t>(applied), 1);
              py::list partial;
              for (const py::handle a : out) partial.append(a[first]);
              signals.raise_stopped(applied, py::tuple(partial));
            }
            return out;
          },
          py::arg("steps"), py::kw_only(), py::arg("behaviour") = false,
          "`steps` steps in C++ without the GIL: (sensors, actions), steps x 53 raw readings after each step and "
          "steps x 3 wheel commands that led to them. With behaviour=True also the index of each action taken "
          "and its probability mu(a_t|s_t) under the behaviour (for off-policy rho = pi / mu).")
      // Every read of the simulator's state takes its lock (run() steps it without the GIL).
      .def_property_readonly("sensors", [](py_simulator& s) { return array_of(s.locked([&] { return Eigen::VectorXd(s.sim.sensors()); })); },
                             "The latest raw readings (53 values, a copy); before any step, the initial ones.")
      .def_property_readonly("action", [](py_simulator& s) { return array_of(s.locked([&] { return Eigen::Vector3d(s.sim.action()); })); },
                             "The wheel commands of the latest step (3 values in [-25, 25]).")
      .def_property_readonly("pose",
                             [](py_simulator& s) {
                               const auto pose = s.locked([&] { return s.sim.pose(); });
                               return py::make_tuple(pose.x, pose.y, pose.heading);
                             },
                             "The true pose (x m, y m, heading rad).")
      .def_property_readonly("cooling", [](py_simulator& s) { return s.locked([&] { return s.sim.cooling(); }); },
                             "Whether the motors are stopped to cool.")
      .def_property_readonly("steps", [](py_simulator& s) { return s.locked([&] { return s.sim.step_count(); }); },
                             "Steps taken so far.")
      .def(
          "save_state", [](py_simulator& s) { return py::bytes(s.locked([&] { return s.sim.save_state(); })); },
          "Everything needed to continue bit-identically (bytes).")
      .def(
          "restore_state",
          [](py_simulator& s, const py::object& state) {
            const std::string bytes = bytes_of(state, "restore_state: state");
            s.locked([&] { s.sim.restore_state(bytes); });
          },
          py::arg("state"),
          "Restores a save_state() (any bytes-like object); raises ValueError, leaving the simulator unchanged, "
          "for a malformed state or one saved with other options.")
      .def("__repr__", [](py_simulator& s) {
        return s.locked([&] {
          std::ostringstream out;
          out << "PenSimulator(steps=" << s.sim.step_count() << ", cooling=" << (s.sim.cooling() ? "True" : "False")
              << ")";
          return out.str();
        });
      });
}

}  // namespace nexting::python
