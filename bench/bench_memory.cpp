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
  nexting::runtime_tile_coder coder = cb::make_tile_coder(1);
  const cb::nexting_horde questions = cb::make_paper_horde(cb::choose_feature_targets(coder.dimension(), 1));
  nexting::learner_bank<Scalar> bank = questions.template make_bank<Scalar>(cb::paper_td_lambda());
  cb::normaliser normalise;
  Eigen::VectorXd unit(cb::sensor_count);
  nexting::sparse_features phi, phi_next;
  typename nexting::learner_bank<Scalar>::vector r, gammas;
  normalise.normalise(sim.sensors(), unit);
  coder.encode(unit, phi);
  for (auto _ : state) {
    for (int t = 0; t < 2000; ++t) {
      normalise.normalise(sim.step(), unit);
      coder.encode(unit, phi_next);
      questions.evaluate(nexting::observation{unit, phi_next}, r, gammas);
      bank.step(phi, phi_next, r, gammas);
      std::swap(phi, phi_next);
    }
    benchmark::DoNotOptimize(bank.predictions().data());
  }
  state.counters["peak_rss_mb"] = peak_rss_mb();
  state.counters["rss_before_mb"] = before;
  state.counters["weights_mb"] = static_cast<double>(bank.size() * bank.feature_dimension() * sizeof(Scalar)) / (1 << 20);
}

}  // namespace

BENCHMARK_TEMPLATE(bm_paper_process, float)->Name("paper_process/float")->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
