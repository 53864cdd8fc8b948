// A rank killed mid-run stops the whole job, with a message, instead of leaving the others waiting in a
// collective: rank 1 kills itself with SIGKILL at step 300 of the sharded Horde, and the ctest test
// (tests/CMakeLists.txt) passes when mpirun reports it and the job ends within the test's timeout.
#include <csignal>
#include <cstdio>

#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/critterbot/wide_horde.hpp>
#include <nexting/distributed/sharded_pipeline.hpp>

namespace cb = nexting::critterbot;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const cb::nexting_horde whole = cb::make_wide_horde(2, 5000);
  const auto make = [](cb::nexting_horde questions) {
    return nexting::make_pipeline<float>(cb::make_tile_coder(1), std::move(questions), cb::paper_td_lambda());
  };
  nexting::distributed::sharded_pipeline<decltype(make(whole))> sharded(MPI_COMM_WORLD, whole, make);
  cb::pen_simulator sim(1);
  sharded.start(sim.sensors());
  for (int t = 1; t <= 1000000; ++t) {
    if (rank == 0) sim.step();
    if (rank == 1 && t == 300) std::raise(SIGKILL);
    sharded.step(sim.sensors());
  }
  std::printf("the job went on without rank 1\n");
  MPI_Finalize();
  return 0;
}
