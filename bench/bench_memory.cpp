// Peak memory of a process that holds the paper-size learner bank (2161 GVFs incl. power, n = 6065,
// float) and runs the full experiment step loop: simulator, tile coder, horde and bank. The counter
// peak_rss_mb is the process's high-water mark (VmHWM), read after 2,000 steps. Run it on its own:
// other benchmarks in the same process would raise the mark.

#include <benchmark/benchmark.h>

#include "peak_memory.hpp"

#include <fstream>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/nexting.hpp>
#include <string>

namespace cb = nexting::critterbot;

namespace {


template <class Scalar>
void bm_paper_process(benchmark::State& state) {
  const double before = peak_rss_mb();
  cb::pen_simulator sim(1);
  cb::nexting_pipeline<Scalar> pipeline = cb::make_paper_pipeline<Scalar>(1);
  const auto& bank = pipeline.learner();
  pipeline.start(sim.sensors());
  for (auto _ : state) {
    for (int t = 0; t < 2000; ++t) pipeline.step(sim.step());
    benchmark::DoNotOptimize(bank.predictions().data());
  }
  state.counters["peak_rss_mb"] = peak_rss_mb();
  state.counters["rss_before_mb"] = before;
  state.counters["weights_mb"] = static_cast<double>(bank.size() * bank.feature_dimension() * sizeof(Scalar)) / (1 << 20);
}

}  // namespace

BENCHMARK_TEMPLATE(bm_paper_process, float)->Name("paper_process/float")->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
