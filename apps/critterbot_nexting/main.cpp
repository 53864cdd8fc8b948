// critterbot_nexting, the program: main_job (main_job.hpp) with the figures drawn by nexting.plot,
// run by its path with NEXTING_PYTHON (python/nexting/plot.py needs numpy and matplotlib only).
#include "main_job.hpp"

int main(int argc, char** argv) {
  critterbot_nexting::main_hooks hooks;
  hooks.draw_figures = [](const std::string& folder, bool off_policy) {
    std::vector<std::string> command = {NEXTING_PYTHON, NEXTING_FIGURES_SCRIPT, folder};
    if (off_policy) command.push_back("--off-policy");
    return critterbot_nexting::run_program(command);
  };
  return critterbot_nexting::main_job(argc, argv, hooks);
}
