// The sharded main job's run_sharded<double> (sharded_job.hpp), compiled in a translation unit of its own.
#include "sharded_job.hpp"

template int critterbot_nexting::run_sharded<double>(MPI_Comm, const critterbot_nexting::options&,
                                                  const nexting::io::checkpoint*, const critterbot_nexting::run_identity&,
                                                  const critterbot_nexting::main_hooks&);
