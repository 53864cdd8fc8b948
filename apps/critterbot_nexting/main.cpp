// critterbot_nexting, the program: main_job (job.cpp) with the figures drawn by nexting.plot, run by its
// path with NEXTING_PYTHON (python/nexting/plot.py needs numpy and matplotlib only). Built with MPI, it
// also runs the wide Horde sharded over the ranks of mpirun (--gvfs: sharded.cpp).
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "main_hooks.hpp"
#include "run_control.hpp"  // run_program

/// The ranks mpirun (Open MPI's, or MPICH's Hydra) started, and this process's rank among them.
static int environment_number(const char* open_mpi, const char* hydra) {
  for (const char* name : {open_mpi, hydra})
    if (const char* value = std::getenv(name)) return std::atoi(value);
  return -1;
}

int main(int argc, char** argv) {
  critterbot_nexting::main_hooks hooks;
  hooks.draw_figures = [](const std::string& folder, bool off_policy) {
    std::vector<std::string> command = {NEXTING_PYTHON, NEXTING_FIGURES_SCRIPT, folder};
    if (off_policy) command.push_back("--off-policy");
    return critterbot_nexting::run_program(command);
  };
  hooks.launched_ranks = std::max(1, environment_number("OMPI_COMM_WORLD_SIZE", "PMI_SIZE"));
  hooks.quiet = environment_number("OMPI_COMM_WORLD_RANK", "PMI_RANK") > 0;
#ifdef NEXTING_WITH_MPI
  hooks.sharded = [&hooks](const critterbot_nexting::options& opt) {
    return critterbot_nexting::sharded_main_job(opt, hooks);
  };
#endif
  return critterbot_nexting::main_job(argc, argv, hooks);
}
