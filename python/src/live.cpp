// nexting.critterbot's live link: RobotLink, a Critterbot (or pen_server) over the Disco protocol, and the
// streaming 10 Hz resampler, for nexting.critterbot.connect. Waiting for a drop releases the GIL; Ctrl-C
// is seen within 100 ms (the link asks Python for signals while it waits) and raises KeyboardInterrupt.
#include <chrono>

#include "common.hpp"
#include "nexting/critterbot/live_resampler.hpp"
#include "nexting/critterbot/robot_link.hpp"

namespace nexting::python {

namespace {

namespace cb = nexting::critterbot;
namespace disco = cb::disco;

std::chrono::milliseconds seconds(double s, const char* what) {
  detail::require(std::isfinite(s) && s > 0 && s <= 86400, "RobotLink: ", what, " must be in (0, 86400] seconds, got ", s);
  return std::chrono::milliseconds(static_cast<long long>(std::ceil(s * 1000)));
}

struct py_link {
  cb::robot_link link;
  cb::live_resampler resampler;
  bool interrupted = false;
  std::mutex busy;

  explicit py_link(cb::link_options o) : link([&] {
    o.stop_requested = [this] {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) interrupted = true;
      return interrupted;
    };
    return std::move(o);
  }()) {}

  /// The next state drop as its 91 labelled values (int64) and its arrival in ms since the link's clock
  /// started, or None after give_up_after without one.
  py::object next_state() {
    disco::critter_state s;
    cb::robot_link::clock::time_point at;
    const bool got = without_gil(busy, [&] {
      interrupted = false;
      return link.next_state(s, at);
    });
    if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt that PyErr_CheckSignals set
    if (!got) return py::none();
    const auto values = disco::labelled_values(s);
    py::array_t<std::int64_t> out(static_cast<py::ssize_t>(values.size()));
    std::copy(values.begin(), values.end(), out.mutable_data());
    py::dict d;
    d["fields"] = out;
    d["time_ms"] = 1000.0 * s.time_seconds + s.time_microseconds / 1000.0;
    d["arrival_ms"] = std::chrono::duration<double, std::milli>(at.time_since_epoch()).count();
    d["reconnected"] = link.reconnected();
    d["sensors"] = array_of(disco::to_sensors(s));
    return d;
  }
};

}  // namespace

void bind_live(py::module_& m) {
  m.attr("state_labels") = disco::state_labels();
  m.attr("default_port") = disco::default_port;
  py::class_<py_link>(m, "RobotLink",
                      "A connection to a Critterbot, or to pen_server, over the robot's Disco protocol: it reads the "
                      "CritterStateDrops the robot streams (about 100 Hz) and sends CritterControlDrops. A robot that "
                      "goes away, goes silent for receive_timeout or sends bytes that are not a Disco frame is "
                      "reconnected with back-off; drops of another name or the wrong size are skipped and counted "
                      "(counters). Use nexting.critterbot.connect for 10 Hz observations.")
      .def(py::init([](const std::string& host, int port, double connect_timeout, double receive_timeout,
                       double give_up_after) {
             cb::link_options o;
             o.host = host;
             o.port = port;
             o.connect_timeout = seconds(connect_timeout, "connect_timeout");
             o.receive_timeout = seconds(receive_timeout, "receive_timeout");
             o.give_up_after = seconds(give_up_after, "give_up_after");
             cb::tcp::detail::address(host, port);  // a bad address or port is a ValueError now, not at the first read
             return std::make_unique<py_link>(o);
           }),
           py::arg("host") = "127.0.0.1", py::arg("port") = disco::default_port, py::kw_only(),
           py::arg("connect_timeout") = 1.0, py::arg("receive_timeout") = 1.0, py::arg("give_up_after") = 30.0)
      .def("next_state", &py_link::next_state,
           "The next state drop: a dict with 'fields' (the 91 values of state_labels, int64), 'sensors' (the "
           "paper's 53 readings, as a log row maps them), 'time_ms' (the drop's Time slot), 'arrival_ms' and "
           "'reconnected' (a new connection came before it); None after give_up_after seconds without one.")
      .def(
          "send",
          [](py_link& l, const py::handle& command, const std::string& mode) {
            auto c = as_array<double>(command, "command", {3});
            disco::critter_control control;
            if (mode == "wheel_space")
              control.mode = static_cast<std::int32_t>(disco::motor_mode::wheel_space);
            else if (mode == "wheel_voltage")
              control.mode = static_cast<std::int32_t>(disco::motor_mode::wheel_voltage);
            else if (mode == "xytheta_space")
              control.mode = static_cast<std::int32_t>(disco::motor_mode::xytheta_space);
            else
              detail::fail("RobotLink.send: mode must be 'wheel_space', 'wheel_voltage' or 'xytheta_space', got '", mode, "'");
            for (std::size_t i = 0; i < 3; ++i) {
              const double v = c.data()[i];
              detail::require(std::isfinite(v) && std::abs(v) <= 1e6, "RobotLink.send: command ", i, " is ", v,
                              "; it must be a finite number (the robot takes whole units, RLPark clamps them to 25)");
              control.command[i] = static_cast<std::int32_t>(v);  // as RLPark: cast to int
            }
            return without_gil(l.busy, [&] { return l.link.send(control); });
          },
          py::arg("command"), py::arg("mode") = "wheel_space",
          "Sends a CritterControlDrop with three commands (wheel velocities in wheel_space). False when not "
          "connected (the next next_state reconnects).")
      .def_property_readonly(
          "counters",
          [](py_link& l) {
            const cb::link_counters c = without_gil(l.busy, [&] { return l.link.counters(); });
            py::dict d;
            d["states"] = c.states;
            d["connections"] = c.connections;
            d["failed_connects"] = c.failed_connects;
            d["timeouts"] = c.timeouts;
            d["closed_by_robot"] = c.closed_by_robot;
            d["framing_errors"] = c.framing_errors;
            d["bad_size_drops"] = c.bad_size_drops;
            d["other_drops"] = c.other_drops;
            d["controls_sent"] = c.controls_sent;
            d["seconds_without_data"] = c.seconds_without_data;
            d["last_fault"] = c.last_fault;
            return d;
          },
          "What the link met: drops, connections, faults (a new dict).")
      .def_property_readonly("connected", [](py_link& l) { return without_gil(l.busy, [&] { return l.link.connected(); }); },
                             "Whether a connection is open now.");

  py::class_<cb::live_resampler>(m, "LiveResampler",
                                 "The log reader's 10 Hz rule for a live stream: add(time_ms, values) returns the "
                                 "100 ms samples it completes (the last values of each bin; an empty bin holds).")
      .def(py::init<double>(), py::arg("max_gap_ms") = 1000.0)
      .def(
          "add",
          [](cb::live_resampler& r, double time_ms, const py::handle& values) {
            auto a = as_array<double>(values, "values");
            detail::require(a.ndim() == 1 && a.shape(0) > 0, "LiveResampler.add: values must be a non-empty 1-D array");
            std::vector<Eigen::VectorXd> ready;
            r.add(time_ms, Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0)), ready);
            py::list out;
            for (const auto& x : ready) out.append(array_of(x));
            return out;
          },
          py::arg("time_ms"), py::arg("values"),
          "One observation at time_ms: returns the 100 ms samples it completes (a list of arrays, usually none or one).")
      .def("restart", &cb::live_resampler::restart, "The next observation starts a new grid (a new connection).")
      .def_property_readonly("empty_bins", &cb::live_resampler::empty_bins, "100 ms bins without an observation, held.")
      .def_property_readonly("restarts", &cb::live_resampler::restarts,
                             "New grids: new connections, a clock that went back, gaps over max_gap_ms.");
}

}  // namespace nexting::python
