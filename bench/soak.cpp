// soak: the paper's workload for a long time (default 1,000,000 steps, about 28 hours of robot time): the
// pen simulator, the tile coder and the 2160 + 1 GVFs in float32, with the divergence guard on. It checks
// that the resident memory does not grow after warm-up, that no prediction or TD error is ever
// non-finite, and reports how stable the step time is, per block of steps.
//
//   build/bench/soak [--steps N] [--block B] [--json FILE]     (make soak)
//
// Exit status 0 when memory stayed flat and every value was finite, 1 otherwise.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/nexting.hpp>
#include <string>
#include <vector>

namespace cb = nexting::critterbot;

namespace {

/// The resident set size now, in MiB (/proc/self/statm), not the peak.
double resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// The q-quantile of v, reordering v in place (no copy: the soak itself must not allocate as it goes).
double quantile(std::vector<float>& v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 1'000'000, block = 100'000;
  std::string json;
  CLI::App app{"soak: the paper's workload for a long time, checking memory, finiteness and step times"};
  app.add_option("--steps", steps, "steps to run (at least two blocks)")->capture_default_str();
  app.add_option("--block", block, "steps per block (at least 1000)")->capture_default_str()->check(CLI::Range(1000L, 1L << 40));
  app.add_option("--json", json, "write the per-block results here");
  CLI11_PARSE(app, argc, argv);
  if (steps < 2 * block) {
    std::fprintf(stderr, "soak: --steps (%ld) must be at least two blocks (2 x %ld)\n", steps, block);
    return 2;
  }

  cb::pen_simulator sim(1);
  cb::nexting_pipeline<float> pipeline = cb::make_paper_pipeline<float>(1);
  const auto& bank = pipeline.learner();
  const auto& coder = pipeline.coder();
  pipeline.start(sim.sensors());

  struct block_result {
    long end;
    double rss_mib, p50_us, p99_us, max_us;
  };
  std::vector<block_result> blocks;
  std::vector<float> times;
  times.reserve(static_cast<std::size_t>(block));
  long non_finite = 0;
  const auto start = std::chrono::steady_clock::now();
  std::printf("soak: %ld steps of %zu GVFs over %zu features (%zu active), float32, blocks of %ld\n", steps,
              bank.size(), coder.dimension(), coder.active_count(), block);
  std::printf("%10s %10s %9s %9s %9s\n", "steps", "RSS MiB", "p50 us", "p99 us", "max us");
  for (long t = 0; t < steps; ++t) {
    const auto before = std::chrono::steady_clock::now();
    try {
      pipeline.step(sim.step());
    } catch (const nexting::divergence_error& e) {
      std::fprintf(stderr, "soak: %s\n", e.what());
      return 1;
    }
    const auto after = std::chrono::steady_clock::now();
    times.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(after - before).count()));
    if (!bank.predictions().allFinite() || !bank.td_errors().allFinite()) ++non_finite;
    if ((t + 1) % block == 0) {
      blocks.push_back({t + 1, resident_mib(), quantile(times, 0.5), quantile(times, 0.99),
                        *std::max_element(times.begin(), times.end())});
      const block_result& b = blocks.back();
      std::printf("%10ld %10.1f %9.1f %9.1f %9.1f\n", b.end, b.rss_mib, b.p50_us, b.p99_us, b.max_us);
      std::fflush(stdout);
      times.clear();
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Memory after warm-up is the first block's; it must not grow by more than 1 MiB after it.
  const double warm = blocks.front().rss_mib, last = blocks.back().rss_mib;
  double most = warm, p50_low = blocks[1].p50_us, p50_high = blocks[1].p50_us;
  for (std::size_t k = 1; k < blocks.size(); ++k) {
    most = std::max(most, blocks[k].rss_mib);
    p50_low = std::min(p50_low, blocks[k].p50_us);
    p50_high = std::max(p50_high, blocks[k].p50_us);
  }
  const bool flat = most - warm <= 1.0;
  std::printf("soak: %ld steps in %.0f s; RSS %.1f MiB after the first block, %.1f at the end (most %.1f): %s\n", steps,
              wall, warm, last, most, flat ? "flat" : "GROWING");
  std::printf("soak: block p50 from %.1f to %.1f us (blocks after the first); non-finite steps: %ld\n", p50_low,
              p50_high, non_finite);
  if (!json.empty()) {
    std::ofstream out(json);
    out << "{\"steps\": " << steps << ", \"gvfs\": " << bank.size() << ", \"wall_seconds\": " << wall
        << ", \"rss_mib_warm\": " << warm << ", \"rss_mib_end\": " << last << ", \"rss_mib_most\": " << most
        << ", \"non_finite_steps\": " << non_finite << ", \"blocks\": [";
    for (std::size_t k = 0; k < blocks.size(); ++k)
      out << (k ? ", " : "") << "{\"end\": " << blocks[k].end << ", \"rss_mib\": " << blocks[k].rss_mib
          << ", \"p50_us\": " << blocks[k].p50_us << ", \"p99_us\": " << blocks[k].p99_us
          << ", \"max_us\": " << blocks[k].max_us << "}";
    out << "]}\n";
  }
  return flat && non_finite == 0 ? 0 : 1;
}
