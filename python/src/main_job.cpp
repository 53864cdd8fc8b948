// python -m nexting: the C++ main job (apps/critterbot_nexting/job.cpp) through the bindings, the
// same code as the critterbot_nexting program, with the figures drawn by a Python callback (nexting.plot)
// instead of a subprocess. The GIL is released while the job runs; its Ctrl-C and SIGTERM handling is
// the program's, and Python's handlers are put back when it returns.
#include <cstdio>
#include <optional>
#include <string>

#include "common.hpp"
#include "main_hooks.hpp"

namespace nexting::python {

void bind_main_job(py::module_& m) {
  m.def(
      "_main_job",
      [](const std::vector<std::string>& args, const py::object& draw_figures, const py::object& progress,
         const std::optional<std::string>& web_dir) {
        std::vector<std::string> owned = args;
        std::vector<char*> argv;
        for (std::string& a : owned) argv.push_back(a.data());
        argv.push_back(nullptr);
        critterbot_nexting::main_hooks hooks;
        if (!draw_figures.is_none())
          hooks.draw_figures = [&draw_figures](const std::string& folder, bool off_policy) {
            std::fflush(stdout);  // the job's lines before the figures' own
            py::gil_scoped_acquire gil;
            try {
              return draw_figures(folder, off_policy).cast<bool>();
            } catch (py::error_already_set& e) {
              e.discard_as_unraisable("nexting: drawing the figures");
              return false;
            }
          };
        if (web_dir) hooks.web = {*web_dir + "/index.html", *web_dir + "/chart.min.js"};
        bool progress_failed = false;
        if (!progress.is_none())
          hooks.progress = [&progress, &progress_failed](long done, long total) {
            if (progress_failed) return;
            py::gil_scoped_acquire gil;
            try {
              progress(done, total);
            } catch (py::error_already_set& e) {  // a broken bar is reported once and never stops the run
              progress_failed = true;
              e.discard_as_unraisable("nexting: the progress bar");
            }
          };
        py::gil_scoped_release release;
        const int status = critterbot_nexting::main_job(static_cast<int>(owned.size()), argv.data(), hooks);
        std::fflush(stdout);
        std::fflush(stderr);
        return status;
      },
      py::arg("args"), py::arg("draw_figures"), py::arg("progress") = py::none(),
      py::arg("web_dir") = py::none(),
      "The critterbot_nexting main job with these arguments (args[0] is the program's name); returns its "
      "exit status. draw_figures(folder, off_policy) -> bool draws a run folder's figures (or None); "
      "progress(done, total), where given, is called instead of the job's own progress bar (at most every "
      "100 ms, never with --no-progress). web_dir: where --serve reads index.html and chart.min.js (default: "
      "where they were at build time).");
}

}  // namespace nexting::python
