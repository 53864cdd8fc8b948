// The offline optimum of equation 5 at the paper's size: T = 120,000 steps of the pen simulator's φ
// (n = 6065, 457 active, the paper's tile coder) and the P = 2160 returns of the paper's horde (53
// sensors and 487 feature components, each at γ ∈ {0, 0.8, 0.95, 0.9875}).
//
// One iteration runs the whole pipeline and times each stage (seconds, as counters):
//   record_s      simulate 1 + 1,000 + T steps, tile-code, evaluate the horde's cumulants into a T×P
//                 float table (1 GB; the only large buffer);
//   returns_s     the returns in place (returns.hpp), and the defined prefix;
//   accumulate_s  run the simulator again (the same seed gives the same φ, so no φ is stored) and
//                 add every defined step to the offline_accumulator: ΦᵀΦ counts and interval sums ΦᵀG;
//   solve_s       ΦᵀΦ + εI, Eigen's LLT, and the 2160 right-hand sides;
//   pipeline_s    all four: the figure the issue bounds by 2 minutes;
//   rmse_s        training_rmse from the statistics (after the pipeline).
// peak_rss_mb is the process's high-water mark (VmHWM) at the end of the pipeline. With the probe
// argument set, the statistics are solved once more with a 100× smaller ridge: ridge_rmse_rel_max/min
// are the largest and smallest relative changes of a GVF's training RMSE (RMSE at the default ε over
// RMSE at ε/100, minus 1), ridge_rmse_vs_rms_max the largest change relative to the RMS of the GVF's
// returns: the default ridge's effect on the fit. rel_rmse_median is the median of RMSE / RMS(G)
// over the GVFs whose returns are not all zero (zero_return_gvfs of them are: features never seen).
// Run it on its own (other benchmarks in the process would raise the peak), e.g.
//   ./build/bench/bench_offline_optimum --benchmark_filter=offline/paper

#include <benchmark/benchmark.h>

#include "peak_memory.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/eval/offline_optimum.hpp>
#include <nexting/eval/returns.hpp>
#include <nexting/nexting.hpp>
#include <string>
#include <vector>

namespace cb = nexting::critterbot;
namespace ev = nexting::eval;

namespace {


class stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return seconds;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

constexpr int warm_up = 1000;

/// The pen simulator after the warm-up, with the paper's tile coder: next() gives φ_0, φ_1, ...
class feature_stream {
 public:
  feature_stream()
      : sim_(1), coder_(cb::make_tile_coder(1)), phi_(coder_.dimension()) {
    for (int t = 0; t < warm_up; ++t) sim_.step();
  }
  const nexting::sparse_features& next() {
    coder_.encode(sim_.step(), phi_);
    return phi_;
  }
  const Eigen::VectorXd& sensors() const { return sim_.sensors(); }
  const Eigen::VectorXd& unit() const { return coder_.scaled(); }
  std::size_t dimension() const { return coder_.dimension(); }

 private:
  cb::pen_simulator sim_;
  nexting::tile_coder coder_;
  nexting::sparse_features phi_;
};

void bm_offline(benchmark::State& state) {
  const auto steps = static_cast<Eigen::Index>(state.range(0));
  const auto threads =
      std::min<std::size_t>(static_cast<std::size_t>(state.range(1)), ev::offline_accumulator::max_threads());
  const bool probe = state.range(2) != 0;
  for (auto _ : state) {
    stopwatch clock;
    const double rss_before = peak_rss_mb();

    // 1. Record: row t holds r_{t+1}, from the observation at t + 1; γ_{t+1} of each trace group likewise.
    const cb::nexting_horde horde =
        cb::make_paper_horde(cb::choose_feature_targets(cb::paper_feature_count, 1), /*with_power=*/false);
    const auto p = static_cast<Eigen::Index>(horde.size());
    ev::row_matrix<float> table(steps, p);
    Eigen::MatrixXd gammas(steps, static_cast<Eigen::Index>(horde.trace_groups().size()));
    std::size_t n = 0;
    {
      feature_stream stream;
      n = stream.dimension();
      Eigen::VectorXf r;
      Eigen::VectorXf next_gammas;
      stream.next();  // φ_0
      for (Eigen::Index t = 0; t < steps; ++t) {
        const nexting::sparse_features& phi_next = stream.next();
        horde.evaluate(nexting::observation{stream.sensors(), stream.unit(), phi_next}, r, next_gammas);
        table.row(t) = r.transpose();
        gammas.row(t) = next_gammas.cast<double>().transpose();
      }
    }
    const double record_s = clock.lap();

    // 2. Returns, in place, and the steps where all 2160 are defined.
    const ev::return_tails tails = ev::compute_returns_in_place(table, gammas, horde.group_of());
    const std::size_t defined = ev::defined_steps(tails);
    const double returns_s = clock.lap();

    // 3. Accumulate the normal equations over the defined prefix.
    ev::offline_accumulator accumulator(n, static_cast<std::size_t>(p));
    accumulator.set_threads(threads);
    {
      feature_stream stream;
      for (std::size_t t = 0; t < defined; ++t)
        accumulator.add(stream.next(), table.row(static_cast<Eigen::Index>(t)));
      accumulator.gram_count(0, 0);  // adds the last batch, so that the time is counted here
    }
    table = ev::row_matrix<float>();  // the 1 GB table is no longer needed
    const double accumulate_s = clock.lap();

    // 4. Solve.
    const ev::offline_solution<float> solution = accumulator.solve<float>();
    const double solve_s = clock.lap();
    const double peak = peak_rss_mb();

    const Eigen::VectorXd rmse = accumulator.training_rmse(solution);
    const double rmse_s = clock.lap();

    state.counters["record_s"] = record_s;
    state.counters["returns_s"] = returns_s;
    state.counters["accumulate_s"] = accumulate_s;
    state.counters["solve_s"] = solve_s;
    state.counters["pipeline_s"] = record_s + returns_s + accumulate_s + solve_s;
    state.counters["rmse_s"] = rmse_s;
    state.counters["peak_rss_mb"] = peak;
    state.counters["rss_before_mb"] = rss_before;
    state.counters["steps"] = static_cast<double>(steps);
    state.counters["defined_steps"] = static_cast<double>(defined);
    state.counters["features"] = static_cast<double>(n);
    state.counters["gvfs"] = static_cast<double>(p);
    state.counters["threads"] = static_cast<double>(threads);
    state.counters["ridge"] = solution.ridge;
    // RMSE normalised by 1/(1 − γ) as in the paper's figure 3, over all GVFs.
    Eigen::VectorXd normalised(p);
    for (Eigen::Index i = 0; i < p; ++i)
      normalised[i] =
          rmse[i] *
          (1.0 - *horde.trace_groups()[horde.group_of()[static_cast<std::size_t>(i)]].constant_gamma);
    std::sort(normalised.data(), normalised.data() + p);
    state.counters["nrmse_median"] = normalised[p / 2];
    state.counters["nrmse_max"] = normalised[p - 1];

    // GVFs whose returns are all 0 (feature targets the robot never saw) fit exactly; the rest:
    const Eigen::VectorXd return_rms =
        (accumulator.return_sum_squares() / static_cast<double>(defined)).cwiseSqrt();
    std::vector<double> nonzero;
    for (Eigen::Index i = 0; i < p; ++i)
      if (return_rms[i] > 0.0) nonzero.push_back(rmse[i] / return_rms[i]);
    std::sort(nonzero.begin(), nonzero.end());
    state.counters["zero_return_gvfs"] = static_cast<double>(p) - static_cast<double>(nonzero.size());
    if (!nonzero.empty()) state.counters["rel_rmse_median"] = nonzero[nonzero.size() / 2];

    if (probe) {
      // The same statistics with a 100x smaller ridge: how much the default ridge changes each GVF's fit.
      ev::offline_options smaller;
      smaller.relative_ridge = ev::offline_options{}.relative_ridge / 100.0;
      const Eigen::VectorXd rmse_small = accumulator.training_rmse(accumulator.solve<float>(smaller));
      double rel_max = -1.0, rel_min = 1.0, scale_max = 0.0;
      for (Eigen::Index i = 0; i < p; ++i) {
        if (return_rms[i] == 0.0) continue;
        scale_max = std::max(scale_max, std::abs(rmse[i] - rmse_small[i]) / return_rms[i]);
        if (rmse_small[i] > 1e-6 * return_rms[i]) {
          rel_max = std::max(rel_max, (rmse[i] - rmse_small[i]) / rmse_small[i]);
          rel_min = std::min(rel_min, (rmse[i] - rmse_small[i]) / rmse_small[i]);
        }
      }
      state.counters["ridge_rmse_rel_max"] = rel_max;  // (RMSE − RMSE at ε/100) / RMSE at ε/100
      state.counters["ridge_rmse_rel_min"] = rel_min;
      state.counters["ridge_rmse_vs_rms_max"] = scale_max;  // |RMSE − RMSE at ε/100| / RMS of the returns
      state.counters["probe_s"] = clock.lap();
    }
    benchmark::DoNotOptimize(solution.weights.data());
  }
}

}  // namespace

// Arguments: T, threads, probe (1: also solve with a 100x smaller ridge and report the change).
BENCHMARK(bm_offline)->Name("offline/paper")->Args({120000, 2, 1})->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(bm_offline)->Name("offline/small")->Args({12000, 2, 0})->Iterations(1)->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
