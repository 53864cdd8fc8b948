// nexting.critterbot's live link: the C++ part of LiveStream, a Critterbot (or pen_server) over the
// Disco protocol at 10 Hz (critterbot/live_stream.hpp). Waiting for a drop releases the GIL; Ctrl-C is seen
// within 100 ms (the link asks Python for signals while it waits) and raises KeyboardInterrupt.
#include <array>
#include <chrono>

#include "common.hpp"
#include "nexting/critterbot/live_stream.hpp"

namespace nexting::python {

namespace {

namespace cb = nexting::critterbot;
namespace disco = cb::disco;

std::chrono::milliseconds seconds(double s, const char* what) {
  detail::require(std::isfinite(s) && s > 0 && s <= 86400, "connect: ", what, " must be in (0, 86400] seconds, got ", s);
  return std::chrono::milliseconds(static_cast<long long>(std::ceil(s * 1000)));
}

struct py_stream {
  cb::live_stream stream;
  bool interrupted = false;
  std::mutex busy;

  py_stream(cb::link_options o, cb::robot_clock clock) : stream([&] {
    o.stop_requested = [this] {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) interrupted = true;
      return interrupted;
    };
    return std::move(o);
  }(), clock) {}

  /// The next 10 Hz sample as (sensors, fields), or None once the link gives up.
  py::object next() {
    cb::live_stream::sample s;
    const bool got = without_gil(busy, [&] {
      interrupted = false;
      return stream.next(s);
    });
    if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt that PyErr_CheckSignals set
    if (!got) return py::none();
    return py::make_tuple(array_of(s.sensors), array_of<std::int64_t>(s.fields));
  }
};

}  // namespace

void bind_live(py::module_& m) {
  m.attr("state_labels") = disco::state_labels();
  m.attr("default_port") = disco::default_port;
  py::class_<py_stream>(m, "_LiveStream", "The C++ part of nexting.critterbot.LiveStream; use connect().")
      .def(py::init([](const std::string& host, int port, const std::string& clock, double connect_timeout,
                       double receive_timeout, double give_up_after) {
             detail::require(clock == "arrival" || clock == "drop", "connect: clock must be 'arrival' or 'drop', got '",
                             clock, "'");
             cb::link_options o;
             o.host = host;
             o.port = port;
             o.connect_timeout = seconds(connect_timeout, "connect_timeout");
             o.receive_timeout = seconds(receive_timeout, "receive_timeout");
             o.give_up_after = seconds(give_up_after, "give_up_after");
             cb::tcp::detail::address(host, port);  // a bad address or port is a ValueError now, not at the first read
             return std::make_unique<py_stream>(o, clock == "drop" ? cb::robot_clock::drop : cb::robot_clock::arrival);
           }),
           py::arg("host") = "127.0.0.1", py::arg("port") = disco::default_port, py::kw_only(), py::arg("clock") = "arrival",
           py::arg("connect_timeout") = 1.0, py::arg("receive_timeout") = 1.0, py::arg("give_up_after") = 30.0)
      .def("next", &py_stream::next,
           "The next 10 Hz sample as (sensors, fields): the 53 readings (float64) and the 91 fields of "
           "state_labels (int64) of the last drop of its 100 ms step; None once give_up_after passes without a drop.")
      .def(
          "send",
          [](py_stream& l, const py::handle& command, const std::string& mode) {
            auto c = as_array<double>(command, "command", {3});
            disco::critter_control control;
            if (mode == "wheel_space")
              control.mode = static_cast<std::int32_t>(disco::motor_mode::wheel_space);
            else if (mode == "wheel_voltage")
              control.mode = static_cast<std::int32_t>(disco::motor_mode::wheel_voltage);
            else if (mode == "xytheta_space")
              control.mode = static_cast<std::int32_t>(disco::motor_mode::xytheta_space);
            else
              detail::fail("LiveStream.send: mode must be 'wheel_space', 'wheel_voltage' or 'xytheta_space', got '", mode, "'");
            for (std::size_t i = 0; i < 3; ++i) {
              const double v = c.data()[i];
              detail::require(std::isfinite(v) && std::abs(v) <= 1e6, "LiveStream.send: command ", i, " is ", v,
                              "; it must be a finite number (the robot takes whole units, RLPark clamps them to 25)");
              control.command[i] = static_cast<std::int32_t>(v);  // as RLPark: cast to int
            }
            return without_gil(l.busy, [&] { return l.stream.link().send(control); });
          },
          py::arg("command"), py::arg("mode") = "wheel_space",
          "Sends a CritterControlDrop with three commands (wheel velocities in wheel_space). False when not "
          "connected (the next next() reconnects).")
      .def_property_readonly(
          "counters",
          [](py_stream& l) {
            const cb::link_counters c = without_gil(l.busy, [&] { return l.stream.link().counters(); });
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
            const std::array<std::uint64_t, 4> more = without_gil(l.busy, [&] {
              return std::array<std::uint64_t, 4>{l.stream.resampler().empty_bins(), l.stream.resampler().restarts(),
                                                  l.stream.missing_readings(), l.stream.incomplete_samples()};
            });
            d["empty_bins"] = more[0];
            d["new_grids"] = more[1];
            d["missing_readings"] = more[2];
            d["incomplete_samples"] = more[3];
            return d;
          },
          "What the link met: drops, connections, faults, 100 ms steps without a drop (held), new grids, -1 readings "
          "taken as missing, samples skipped before every sensor had a reading (a new dict).")
      .def_property_readonly("connected",
                             [](py_stream& l) { return without_gil(l.busy, [&] { return l.stream.link().connected(); }); },
                             "Whether a connection is open now.");

}

}  // namespace nexting::python
