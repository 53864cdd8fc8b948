// The main job's run<double> (main_job.hpp), compiled in a translation unit of its own.
#include "main_job.hpp"

template int critterbot_nexting::run<double>(const critterbot_nexting::options&, const nexting::io::checkpoint*,
                                          critterbot_nexting::run_identity, const critterbot_nexting::main_hooks&);
