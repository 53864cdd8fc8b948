// The sharded main job (--gvfs, under mpirun): sharded_main_job, declared in main_hooks.hpp, with
// sharded_job<float> and sharded_job<double> (sharded_job.hpp). Only a program built with MPI has it.
#include "sharded_job.hpp"

namespace critterbot_nexting {

int sharded_main_job(const options& given, const main_hooks& hooks) {
  options opt = given;  // a resume replaces it with the saved run's
  mpi_session mpi;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  try {
    std::optional<nexting::io::checkpoint> resume;
    std::optional<run_folder_lock> lock;  // rank 0's hold on a resumed run's folder
    run_identity identity;
    on_all_ranks(MPI_COMM_WORLD, [&] {
      if (rank == 0 && !opt.resume.empty()) lock = lock_run_folder(opt.resume);
      nexting::require(opt.gvfs > 0 || !opt.resume.empty(), "under mpirun critterbot_nexting learns a wide Horde: give "
                       "--gvfs N (the paper's 2161 GVFs fit one process)");
      if (!opt.resume.empty()) {
        resume = read_run_checkpoint(opt.resume);
        opt = resumed_sharded_options(opt, *resume, ranks);
        identity = read_run_identity(opt.resume);
        require_same_run(identity, run_identity::decode(resume->section("identity")), opt.resume);
      } else {
        opt.log = absolute_path(opt.log);
        opt.ranges_from = absolute_path(opt.ranges_from);
        measure_ranges_from(opt);
      }
    });
    const nexting::io::checkpoint* from = resume ? &*resume : nullptr;
    return opt.use_double ? sharded_job<double>(MPI_COMM_WORLD, opt).run(from, identity, hooks)
                          : sharded_job<float>(MPI_COMM_WORLD, opt).run(from, identity, hooks);
  } catch (const agreed_error& e) {
    if (rank == 0) std::fprintf(stderr, "\ncritterbot_nexting: error: %s\n", e.what());
    return stop_signal != 0 ? 128 + stop_signal : 1;  // a signal that ended a blocking open or read
  } catch (const std::exception& e) {  // a rank's own: the others may wait for it in a collective
    std::fprintf(stderr, "\ncritterbot_nexting: rank %d of %d: error: %s\n", rank, ranks, e.what());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

}  // namespace critterbot_nexting
