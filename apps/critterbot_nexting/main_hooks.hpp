#pragma once
// The main job as its callers see it: main_job() and what they give it (main_hooks). The job itself is
// compiled once, in job.cpp (the critterbot_nexting_job library); the critterbot_nexting program
// (main.cpp) and Python's python -m nexting (python/src/main_job.cpp) include only this header.

#include <functional>
#include <string>

namespace critterbot_nexting {

struct options;  // cli.hpp

/// Where the live view's page and Chart.js are read from: by default where they were at build time (the
/// source tree's web/ and Debian's libjs-chart.js); an installed Python package names its own copies.
struct web_files {
  std::string page = NEXTING_WEB_DIR "/index.html";
  std::string chart_js = NEXTING_CHART_JS;
};

/// What the caller of main_job provides: how the figures of a run folder are drawn (nexting.plot), as
/// draw_figures(folder, off_policy); true when they were. Empty: no figures.
struct main_hooks {
  std::function<bool(const std::string& folder, bool off_policy)> draw_figures;
  /// Where set, the step loop reports its progress here (steps done, steps asked for; at most every
  /// 100 ms and at the end) instead of drawing its own bar on stderr. Not called with --no-progress.
  std::function<void(long done, long total)> progress;
  /// The live view's page and Chart.js (default: where they were at build time).
  web_files web;
  /// The wide Horde's job (--gvfs, sharded over MPI ranks: sharded_main_job), where this program has MPI.
  std::function<int(const options&)> sharded;
  /// The ranks mpirun started this program as (1: not under mpirun). With more, the job is sharded.
  int launched_ranks = 1;
  /// Say nothing while parsing the command line (an MPI rank other than 0: rank 0 says it).
  bool quiet = false;
};

/// The program: parses argv (CLI11: --help, usage errors) and runs the job; returns the exit status
/// (job.cpp).
int main_job(int argc, char** argv, const main_hooks& hooks);

/// critterbot_nexting --gvfs N (or --resume of such a run), on the ranks of MPI_COMM_WORLD; every rank
/// returns the same exit status (sharded.cpp, in a program built with MPI).
int sharded_main_job(const options& given, const main_hooks& hooks);

}  // namespace critterbot_nexting
