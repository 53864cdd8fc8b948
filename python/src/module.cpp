// The nexting._nexting extension module: numpy in and out over the header-only C++ library.
#include "common.hpp"

#include "nexting/config.hpp"
#include "nexting/learn/learner_bank.hpp"

PYBIND11_MODULE(_nexting, m) {
  namespace py = pybind11;
  m.doc() = "C++ core of nexting: tile coders, GVF questions, the TD(lambda) learner bank, the Critterbot "
            "adapter and the evaluation tools. Import `nexting`, not this module.";
  m.attr("__version__") = NEXTING_VERSION_STRING;
  // nexting::invalid_input is a std::invalid_argument, which pybind11 already raises as ValueError; say so
  // explicitly so that no later change of pybind11 can turn bad input into a RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const nexting::invalid_input& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const nexting::divergence_error& e) {
      // A prediction stopped being finite (the bank's guard); Python's name for a numeric failure.
      PyErr_SetString(PyExc_FloatingPointError, e.what());
    } catch (const std::bad_alloc& e) {
      // nexting::memory_error says what would not fit (pybind11's own translation may drop the message).
      PyErr_SetString(PyExc_MemoryError, e.what());
    } catch (const py::cast_error& e) {
      // A Python object of the wrong type for an argument (pybind11 would raise RuntimeError).
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });
  nexting::python::bind_features(m);
  nexting::python::bind_learn(m);
  nexting::python::bind_horde(m);
  nexting::python::bind_pipeline(m);
  auto critterbot = m.def_submodule("critterbot", "The Critterbot robot of the paper: its sensors, tile coding, "
                                                  "questions, .crtrlog logs and the pen simulator.");
  nexting::python::bind_critterbot(critterbot);
  nexting::python::bind_live(critterbot);
  auto eval = m.def_submodule("eval", "Offline evaluation: returns, the least-squares optimum, learning curves.");
  nexting::python::bind_eval(eval);
  nexting::python::bind_main_job(m);
}
