// The main job, compiled once: main_job() with run<float> and run<double> (main_job.hpp), most of the
// program's code. The critterbot_nexting program and the Python module both link it
// (cmake/critterbot_nexting_job.cmake).
#include "main_job.hpp"

namespace critterbot_nexting {

/// The program: parses argv (CLI11: --help, usage errors) and runs the job; returns the exit status.
int main_job(int argc, char** argv, const main_hooks& hooks) {
  options opt;
  {
    std::optional<silenced_output> silence;
    if (hooks.quiet) silence.emplace();
    if (const std::optional<int> exit_code = parse(argc, argv, opt)) return *exit_code;
  }
  try {
    std::optional<nexting::io::checkpoint> resume;
    std::optional<run_folder_lock> lock;  // a resumed run's folder is this process's until it returns
    if (!opt.resume.empty()) {
      if (hooks.launched_ranks == 1) lock = lock_run_folder(opt.resume);  // under mpirun: the sharded job's rank 0
      resume = read_run_checkpoint(opt.resume);
    } else {
      opt.log = absolute_path(opt.log);  // a resume from another directory finds the same files
      opt.ranges_from = absolute_path(opt.ranges_from);
    }
    if (opt.gvfs > 0 || hooks.launched_ranks > 1 || (resume && resume->has(shards_section))) {
      lock.reset();  // the sharded job takes the folder's lock on its rank 0
      nexting::require(static_cast<bool>(hooks.sharded), opt.gvfs > 0 ? "--gvfs" : hooks.launched_ranks > 1 ? "mpirun" : "a sharded run",
                       " runs the wide Horde sharded over MPI ranks, which this build of the main job lacks: run the "
                       "critterbot_nexting program built with MPI (apt install libopenmpi-dev openmpi-bin, then "
                       "configure again), or nexting.mpi from Python");
      return hooks.sharded(opt);
    }
    nexting::require(!opt.threads_given, "--threads goes with a wide run (--gvfs); ", opt.resume,
                     " holds a run of the paper's Horde");
    if (resume) {
      opt = resumed_options(opt, *resume);
      const run_identity identity = read_run_identity(opt.resume);
      require_same_run(identity, run_identity::decode(resume->section("identity")), opt.resume);
      return opt.use_double ? run<double>(opt, &*resume, identity, hooks) : run<float>(opt, &*resume, identity, hooks);
    }
    measure_ranges_from(opt);
    return opt.use_double ? run<double>(opt, nullptr, {}, hooks) : run<float>(opt, nullptr, {}, hooks);
  } catch (const std::exception& e) {
    if (!hooks.quiet) std::fprintf(stderr, "\ncritterbot_nexting: error: %s\n", e.what());
    return stop_signal != 0 ? 128 + stop_signal : 1;  // a signal that ended a blocking open or read
  }
}
}  // namespace critterbot_nexting
