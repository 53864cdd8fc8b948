// The sharded Horde's cost (docs/scale-out.md): run under mpirun with K ranks,
//   mpirun -np K build/bench/sharded_cost --gvfs P --steps S [--threads T] [--gather-every G]
// Rank 0 runs the pen simulator; each step its observation is broadcast and every rank learns its GVFs of
// the wide Horde (critterbot/wide_horde.hpp). Per step, each rank times the broadcast, its own learning,
// and the agreement on how the step went (which waits for the slowest rank); every G steps the
// predictions are gathered to rank 0, timed too. Prints one JSON object: per-step medians (p50) after a
// warm-up, the slowest rank's for the learning, and the bytes each step sends.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/critterbot/wide_horde.hpp>
#include <nexting/distributed/sharded_pipeline.hpp>
#include <nexting/nexting.hpp>

#include "peak_memory.hpp"

namespace cb = nexting::critterbot;
namespace nd = nexting::distributed;

namespace {

/// The q-quantile of v (0.5: the median).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::size_t gvfs = 100000, threads = 1, timescales = 0;
  long steps = 1000, gather_every = 10;
  CLI::App app{"The sharded Horde's cost per step, under mpirun"};
  app.add_option("--gvfs", gvfs, "GVFs of the wide Horde")->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "steps (the first fifth, at most 200, are a warm-up)")->check(CLI::PositiveNumber);
  app.add_option("--timescales", timescales, "timescales of the wide Horde, cut to --gvfs (default: the fewest that give --gvfs)");
  app.add_option("--threads", threads, "OpenMP threads of each rank's bank")->check(CLI::Range(1, 256));
  app.add_option("--gather-every", gather_every, "steps between gathers of the predictions (0: none)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    MPI_Finalize();
    return code;
  }
  const long warmup = std::min(200L, steps / 5);

  // One shard of a larger Horde: --timescales of that Horde, cut to this rank's share of it.
  const cb::nexting_horde whole = cb::make_wide_horde(timescales > 0 ? timescales : cb::wide_timescales_for(gvfs), gvfs);
  const auto make = [&](cb::nexting_horde questions) {
    auto p = nexting::make_pipeline<float>(cb::make_tile_coder(1), std::move(questions), cb::paper_td_lambda());
    p.learner().set_threads(threads);
    return p;
  };
  const auto made = std::chrono::steady_clock::now();
  nd::sharded_pipeline<decltype(make(whole.subset(0, 1)))> sharded(MPI_COMM_WORLD, whole, make);
  cb::pen_simulator sim(1);
  sharded.start(sim.sensors());
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - made).count();

  std::vector<double> step_us, learn_us, broadcast_us, agreement_us, gather_us;
  typename decltype(sharded)::vector predictions;
  for (long t = 1; t <= steps; ++t) {
    if (rank == 0) sim.step();
    const nd::communication_counts before = sharded.counts();
    const auto start = std::chrono::steady_clock::now();
    sharded.step(sim.sensors());
    const double step = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    const nd::communication_counts& after = sharded.counts();
    const double b = 1e6 * (after.broadcast_seconds - before.broadcast_seconds);
    const double a = 1e6 * (after.agreement_seconds - before.agreement_seconds);
    if (t > warmup) {
      step_us.push_back(step);
      broadcast_us.push_back(b);
      agreement_us.push_back(a);
      learn_us.push_back(step - b - a);
    }
    if (gather_every > 0 && t % gather_every == 0) {
      const double g0 = sharded.counts().gather_seconds;
      sharded.gather_predictions(predictions);
      if (t > warmup) gather_us.push_back(1e6 * (sharded.counts().gather_seconds - g0));
    }
  }
  // The slowest rank's learning is what a step waits for.
  double mine[3] = {median(learn_us), median(broadcast_us), median(agreement_us)}, slowest[3] = {};
  MPI_Reduce(mine, slowest, 3, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  const double resident_mb = peak_rss_mb();
  double peak_mb = 0.0;
  MPI_Reduce(&resident_mb, &peak_mb, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  if (rank == 0) {
    const double bytes_per_step = static_cast<double>(sharded.counts().broadcast_bytes) / static_cast<double>(steps + 1);
    std::printf("{\"ranks\": %d, \"threads\": %zu, \"gvfs\": %zu, \"timescales\": %zu, \"rank0_gvfs\": %zu, "
                "\"rank0_trace_groups\": %zu, \"steps\": %ld, "
                "\"step_p50_us\": %.1f, \"step_p99_us\": %.1f, \"learn_p50_us_slowest_rank\": %.1f, "
                "\"broadcast_p50_us\": %.2f, \"agreement_p50_us_rank0\": %.2f, \"gather_predictions_p50_us\": %.1f, "
                "\"broadcast_bytes_per_step\": %.0f, \"gather_bytes_per_gather\": %zu, \"peak_rss_mb_per_rank\": %.0f, "
                "\"setup_s\": %.1f}\n",
                sharded.ranks(), threads, sharded.size(), whole.trace_groups().size(), sharded.range().size(),
                sharded.local().learner().group_count(), steps, median(step_us),
                quantile(step_us, 0.99), slowest[0], median(broadcast_us), median(agreement_us), median(gather_us),
                bytes_per_step, sharded.size() * sizeof(float), peak_mb, setup);
  }
  MPI_Finalize();
  return 0;
}
