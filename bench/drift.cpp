// drift: does the change-following step's rounding grow over a long run? The pen simulator and the paper's
// tile coder drive three banks of the same learner and questions (each of the first 54 scaled sensors at the
// paper's four timescales, 216 GVFs; λ = 0 for TDC): float with the change-following step, float with the
// full pass as it was before issue 14 (fold_epochs = 1), and double with that full pass as the reference.
// Every block of steps it prints the worst and the median error of each float bank's predictions against
// the reference's over that block, normalised as the paper does: |v − v_ref| (1 − γ), since the cumulants
// lie in [0, 1] and the returns in [0, 1/(1 − γ)].
//
//   build/bench/drift [--learner NAME] [--steps N] [--block B] [--rebase-every K] [--csv FILE]   (make drift)
//
// Exit status 0 when the change-following bank's worst error in the last tenth of the blocks is at most
// twice that of the first tenth (it does not grow) and within 1e-4, 1 otherwise.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/nexting.hpp>
#include <string>
#include <vector>

namespace cb = nexting::critterbot;

namespace {

struct options {
  long steps = 1000000, block = 10000, rebase_every = 1000;
  std::string learner = "td", csv;
};

template <class Learner>
int run(const options& o) {
  constexpr std::size_t sensors = 54, p = sensors * cb::paper_gammas.size();
  std::vector<nexting::trace_group> groups;
  const double lambda = std::is_same_v<Learner, nexting::tdc> ? 0.0 : cb::paper_lambda;
  for (double gamma : cb::paper_gammas) groups.push_back(nexting::trace_group::constant(gamma, lambda));
  std::vector<std::size_t> group_of(p);
  for (std::size_t i = 0; i < p; ++i) group_of[i] = i % groups.size();
  Learner following;
  following.alpha = cb::paper_td_lambda().alpha;
  if constexpr (Learner::two_weight_vectors) following.beta = following.alpha / 10;
  nexting::bank_options following_options, full;
  following_options.rebase_every = static_cast<std::uint64_t>(o.rebase_every);
  full.follow_changes = false;  // the full pass, each ended epoch folded before the next ends
  full.fold_epochs = 1;
  nexting::learner_bank<float, Learner> fast(cb::paper_feature_count, groups, group_of, following, following_options),
      slow(cb::paper_feature_count, groups, group_of, following, full);
  nexting::learner_bank<double, Learner> reference(cb::paper_feature_count, groups, group_of, following, full);
  const long steps = o.steps, block = o.block;
  std::printf("learner %s, %ld steps, rebase every %ld\n", o.learner.c_str(), steps, o.rebase_every);
  cb::pen_simulator sim(1);
  nexting::tile_coder coder = cb::make_tile_coder(1);
  nexting::sparse_features phi = coder.encode(sim.step()), phi_next;
  Eigen::VectorXf r(static_cast<Eigen::Index>(p));
  Eigen::VectorXd r_double(static_cast<Eigen::Index>(p));
  std::vector<double> fast_errors, slow_errors;
  std::vector<std::vector<double>> rows;  // per block: step, worst and median of each float bank
  const auto normalised = [&](std::size_t i, double v, double v_ref) {
    return std::abs(v - v_ref) * (1.0 - cb::paper_gammas[i % cb::paper_gammas.size()]);
  };
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::printf("%10s %14s %14s %14s %14s  (|v - v_ref| (1 - gamma), v_ref: the double bank)\n", "step", "following max",
              "following p50", "full pass max", "full pass p50");
  for (long t = 0; t < steps; ++t) {
    coder.encode(sim.step(), phi_next);
    const Eigen::VectorXd& scaled = coder.scaled();
    for (std::size_t i = 0; i < p; ++i) {
      r_double[static_cast<Eigen::Index>(i)] = static_cast<double>(static_cast<float>(scaled[static_cast<Eigen::Index>(i / groups.size())]));
      r[static_cast<Eigen::Index>(i)] = static_cast<float>(r_double[static_cast<Eigen::Index>(i)]);
    }
    fast.step(phi, phi_next, r);
    slow.step(phi, phi_next, r);
    reference.step(phi, phi_next, r_double);
    std::swap(phi, phi_next);
    if (t < 1000) continue;  // the first steps, from zero weights, are not rounding
    for (std::size_t i = 0; i < p; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      fast_errors.push_back(normalised(i, fast.predictions()[k], reference.predictions()[k]));
      slow_errors.push_back(normalised(i, slow.predictions()[k], reference.predictions()[k]));
    }
    if ((t + 1) % block == 0) {
      const double fast_max = *std::max_element(fast_errors.begin(), fast_errors.end());
      const double slow_max = *std::max_element(slow_errors.begin(), slow_errors.end());
      rows.push_back({static_cast<double>(t + 1), fast_max, median(fast_errors), slow_max, median(slow_errors)});
      std::printf("%10ld %14.3g %14.3g %14.3g %14.3g\n", t + 1, rows.back()[1], rows.back()[2], rows.back()[3],
                  rows.back()[4]);
      std::fflush(stdout);
      fast_errors.clear();
      slow_errors.clear();
    }
  }
  if (!o.csv.empty()) {
    std::ofstream out(o.csv);
    out << "step,following_max,following_p50,full_max,full_p50\n";
    for (const auto& row : rows) out << row[0] << ',' << row[1] << ',' << row[2] << ',' << row[3] << ',' << row[4] << '\n';
  }
  if (rows.size() < 10) {
    std::printf("too few blocks (%zu) to judge growth\n", rows.size());
    return 0;
  }
  const std::size_t tenth = rows.size() / 10;
  double first = 0.0, last = 0.0;
  for (std::size_t k = 0; k < tenth; ++k) {
    first = std::max(first, rows[k][1]);
    last = std::max(last, rows[rows.size() - 1 - k][1]);
  }
  const bool flat = last <= 2.0 * first && last <= 1e-4;
  std::printf("change-following worst error: first tenth %.3g, last tenth %.3g: %s\n", first, last,
              flat ? "it does not grow" : "MISSED: it grows or exceeds 1e-4");
  return flat ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  options o;
  std::vector<std::string> names;  // the learner list's (nexting/learn/learners.hpp)
  nexting::for_each_learner([&](const auto& entry) { names.emplace_back(entry.name); });
  bool list = false;
  CLI::App app{"drift: the change-following step's rounding over a long run, against a double bank"};
  const auto positive = CLI::Range(1L, std::numeric_limits<long>::max());
  app.add_option("--learner", o.learner, "the learner of the three banks")->capture_default_str()
      ->check(CLI::IsMember(names));
  app.add_option("--steps", o.steps, "steps to run")->capture_default_str()->check(positive);
  app.add_option("--block", o.block, "steps per block of errors")->capture_default_str()->check(positive);
  app.add_option("--rebase-every", o.rebase_every, "the change-following step's rebase_every")
      ->capture_default_str()->check(positive);
  app.add_option("--csv", o.csv, "write the per-block errors here");
  app.add_flag("--list", list, "print the learners' names, one a line, and exit");
  CLI11_PARSE(app, argc, argv);
  if (list) {
    for (const std::string& name : names) std::printf("%s\n", name.c_str());
    return 0;
  }
  return nexting::with_learner(o.learner, [&](const auto& entry) {
    return run<typename std::decay_t<decltype(entry)>::type>(o);
  });
}
