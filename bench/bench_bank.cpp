// One TD(λ) step of every GVF at the paper's size (2160 GVFs, n = 6065, 457 active, 4 γ, λ = 0.9),
// three ways, on the same feature stream:
//   bank       nexting::learner_bank, the library;
//   textbook   per-GVF dense weights and traces, equations 3 and 4 literally (the tests' reference);
//   bound      the least memory traffic an exact step needs: read θ at φ_{t+1}, update it at φ_t.
// Plus the scale sweeps: P up to 500,000 GVFs, and the active count; and every other learner of the bank
// (replacing-trace and true-online TD(λ), GTD(λ), TDC) beside TD(λ) in the same run, with the lower bound
// of the gradient-TD learners' step.
//
// The change-following step (issue 14) against the full pass (follow_changes off: the step before it),
// alternating in one run, at the paper's size and at 100,000 GVFs, and over streams whose change rate is
// set; with its lower bound, which read-modify-writes only the columns that change.
//
// The stream is the pen simulator's: 1,024 consecutive φ after 1,000 warm-up steps; from one step to
// the next 10-20% of the active features change (each figure reports the stream's change rate). The
// active-count sweep uses synthetic streams with a set change rate. Each benchmark also reports the per-step median and
// p99 (p50_us, p99_us), timed step by step. bench/report.py turns the JSON into ratios.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/nexting.hpp>
#include <random>
#include <type_traits>
#include <utility>
#include <vector>

#include "../tests/reference_td_lambda.hpp"

namespace cb = nexting::critterbot;
using nexting::sparse_features;

namespace {

/// 1,024 consecutive feature vectors of the pen simulator with the paper's tile coder.
const std::vector<sparse_features>& paper_stream() {
  static const std::vector<sparse_features> stream = [] {
    cb::pen_simulator sim(1);
    nexting::tile_coder coder = cb::make_tile_coder(1);
    std::vector<sparse_features> phis;
    for (int t = 0; t < 1000 + 1024; ++t) {
      sim.step();
      if (t >= 1000) phis.push_back(coder.encode(sim.sensors()));
    }
    return phis;
  }();
  return stream;
}

/// `active` features of n = 6065 (one of them a bias, which never changes), of which exactly
/// round(rate × (active − 1)) are replaced by features not active before, each step.
std::vector<sparse_features> stream_with_change_rate(std::size_t active, double rate, std::size_t steps) {
  const std::size_t n = cb::paper_feature_count;
  std::mt19937_64 rng(11);
  std::vector<std::uint32_t> current;
  std::vector<bool> used(n, false);
  while (current.size() + 1 < active) {
    const auto j = static_cast<std::uint32_t>(rng() % (n - 1));
    if (!used[j]) used[j] = true, current.push_back(j);
  }
  const auto changes = static_cast<std::size_t>(std::lround(rate * static_cast<double>(current.size())));
  std::vector<sparse_features> phis;
  for (std::size_t t = 0; t < steps; ++t) {
    std::shuffle(current.begin(), current.end(), rng);
    std::vector<std::uint32_t> leaving(current.begin(), current.begin() + static_cast<std::ptrdiff_t>(changes));
    for (std::size_t k = 0; k < changes; ++k) {
      std::uint32_t j;
      do j = static_cast<std::uint32_t>(rng() % (n - 1));
      while (used[j]);
      used[j] = true;
      current[k] = j;
    }
    for (std::uint32_t j : leaving) used[j] = false;
    sparse_features phi(n, current.begin(), current.end());
    phi.push_back(n - 1);
    phis.push_back(phi);
  }
  return phis;
}

/// The mean fraction of φ_t's features that are not in φ_{t+1}.
double change_rate(const std::vector<sparse_features>& stream) {
  double sum = 0.0;
  for (std::size_t t = 0; t + 1 < stream.size(); ++t) {
    std::size_t leaving = 0;
    for (auto j : stream[t]) leaving += !stream[t + 1].contains(j);
    sum += static_cast<double>(leaving) / static_cast<double>(stream[t].active_count());
  }
  return sum / static_cast<double>(stream.size() - 1);
}

/// Of the features that leave φ (in φ_t, not in φ_{t+1}), the share that is active again within
/// `steps` steps (counting only the leavings that have that many steps after them in the stream).
double share_back_within(const std::vector<sparse_features>& stream, std::size_t steps) {
  std::size_t leavings = 0, back = 0;
  for (std::size_t t = 0; t + 1 + steps < stream.size(); ++t)
    for (auto j : stream[t]) {
      if (stream[t + 1].contains(j)) continue;
      ++leavings;
      for (std::size_t k = t + 2; k <= t + 1 + steps; ++k)
        if (stream[k].contains(j)) {
          ++back;
          break;
        }
    }
  return leavings ? static_cast<double>(back) / static_cast<double>(leavings) : 0.0;
}

/// The paper's four timescales; GVF i uses γ_{i mod 4}.
std::vector<nexting::trace_group> paper_groups() {
  std::vector<nexting::trace_group> groups;
  for (double gamma : cb::paper_gammas) groups.push_back(nexting::trace_group::constant(gamma, cb::paper_lambda));
  return groups;
}
std::vector<std::size_t> round_robin(std::size_t p) {
  std::vector<std::size_t> group_of(p);
  for (std::size_t i = 0; i < p; ++i) group_of[i] = i % 4;
  return group_of;
}

/// Steps that warm the traces up before a benchmark times any: fewer where a step is long.
std::size_t warm_up_steps(std::size_t p) { return p > 50000 ? 40 : 200; }

template <class Scalar>
std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> cumulant_ring(std::size_t p) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> ring(8, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>(p));
  for (auto& r : ring)
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = static_cast<Scalar>(unit(rng));
  return ring;
}

/// Times each step on its own, so that the median and p99 per step can be reported.
class step_timer {
 public:
  template <class F>
  void time(F&& step) {
    const auto start = std::chrono::steady_clock::now();
    step();
    us_.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  }
  double median() {
    if (us_.empty()) return 0.0;
    std::nth_element(us_.begin(), us_.begin() + static_cast<std::ptrdiff_t>(us_.size() / 2), us_.end());
    return us_[us_.size() / 2];
  }
  void report(benchmark::State& state) {
    if (us_.empty()) return;
    std::sort(us_.begin(), us_.end());
    state.counters["p50_us"] = us_[us_.size() / 2];
    state.counters["p99_us"] = us_[std::min(us_.size() - 1, us_.size() * 99 / 100)];
    state.counters["max_us"] = us_.back();
  }

 private:
  std::vector<double> us_;
};

/// One step of each, timed in turns: which goes first alternates with `turn`, so that neither always runs
/// on the cache that the other left, and the machine's drift falls on both.
template <class A, class B>
void time_in_turns(std::size_t turn, step_timer& a_timer, A&& a, step_timer& b_timer, B&& b) {
  if (turn % 2) {
    a_timer.time(a);
    b_timer.time(b);
  } else {
    b_timer.time(b);
    a_timer.time(a);
  }
}

/// The step before issue 14, the baseline of its targets: the full pass, with every feature's fold of
/// an ended epoch done before the next epoch ends (fold_epochs = 1).
nexting::bank_options full_pass_options() {
  nexting::bank_options options;
  options.follow_changes = false;
  options.fold_epochs = 1;
  return options;
}

template <class Scalar>
void run_bank(benchmark::State& state, const std::vector<sparse_features>& stream, std::size_t p, std::size_t threads,
              bool divergence_guard = true, bool follow_changes = true) {
  nexting::bank_options options = follow_changes ? nexting::bank_options{} : full_pass_options();
  options.check_divergence = divergence_guard;
  nexting::learner_bank<Scalar> bank(cb::paper_feature_count, paper_groups(), round_robin(p), cb::paper_td_lambda(),
                                     options);
  bank.set_threads(threads);
  const auto ring = cumulant_ring<Scalar>(p);
  const std::size_t warm = warm_up_steps(p);
  for (std::size_t t = 0; t + 1 < std::min<std::size_t>(stream.size(), warm); ++t)
    bank.step(stream[t], stream[t + 1], ring[t % ring.size()]);
  step_timer timer;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t % (stream.size() - 1);
    timer.time([&] { bank.step(stream[k], stream[k + 1], ring[t % ring.size()]); });
    benchmark::DoNotOptimize(bank.predictions().data());
    ++t;
  }
  timer.report(state);
  state.counters["gvfs"] = static_cast<double>(p);
  state.counters["threads"] = static_cast<double>(threads);
  state.counters["active"] = static_cast<double>(stream.front().active_count());
  state.counters["change_rate"] = change_rate(stream);
}

/// The change-following step against the full pass, alternating step by step on the same stream, so that
/// the machine's drift falls on both; the counters are each one's per-step median and the speed-up.
template <class Scalar>
void run_following_vs_full(benchmark::State& state, const std::vector<sparse_features>& stream, std::size_t p,
                           std::size_t threads, double target) {
  nexting::learner_bank<Scalar> fast(cb::paper_feature_count, paper_groups(), round_robin(p), cb::paper_td_lambda()),
      slow(cb::paper_feature_count, paper_groups(), round_robin(p), cb::paper_td_lambda(), full_pass_options());
  fast.set_threads(threads);
  slow.set_threads(threads);
  const auto ring = cumulant_ring<Scalar>(p);
  const std::size_t warm = warm_up_steps(p);
  for (std::size_t t = 0; t + 1 < std::min<std::size_t>(stream.size(), warm); ++t) {
    fast.step(stream[t], stream[t + 1], ring[t % ring.size()]);
    slow.step(stream[t], stream[t + 1], ring[t % ring.size()]);
  }
  step_timer mine, reference;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t % (stream.size() - 1);
    const auto& r = ring[t % ring.size()];
    const auto step_fast = [&] { fast.step(stream[k], stream[k + 1], r); };
    const auto step_slow = [&] { slow.step(stream[k], stream[k + 1], r); };
    time_in_turns(t++, mine, step_fast, reference, step_slow);
    benchmark::DoNotOptimize(fast.predictions().data());
  }
  const double p50 = mine.median(), full_p50 = reference.median();
  state.counters["following_p50_us"] = p50;
  state.counters["full_p50_us"] = full_p50;
  state.counters["speedup"] = full_p50 / p50;
  state.counters["target"] = target;
  state.counters["gvfs"] = static_cast<double>(p);
  state.counters["threads"] = static_cast<double>(threads);
  state.counters["change_rate"] = change_rate(stream);
}

// The simulator's stream: P, threads; the targets (2x at the paper's size, 2.5x at 100,000 GVFs).
template <class Scalar>
void bm_following_vs_full(benchmark::State& state) {
  const auto p = static_cast<std::size_t>(state.range(0));
  run_following_vs_full<Scalar>(state, paper_stream(), p, static_cast<std::size_t>(state.range(1)),
                                p >= 100000 ? 2.5 : 2.0);
}

// A set change rate (percent) at the paper's size; where everything changes the target is "no worse":
// at least 1 / 1.2 of the full pass's speed.
template <class Scalar>
void bm_following_change_rate(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0)) / 100.0;
  run_following_vs_full<Scalar>(state, stream_with_change_rate(457, rate, 257), cb::paper_gvf_count, 1,
                                rate >= 1.0 ? 1.0 / 1.2 : 0.0);
}

template <class Scalar>
void bm_bank(benchmark::State& state) {
  run_bank<Scalar>(state, paper_stream(), static_cast<std::size_t>(state.range(0)), static_cast<std::size_t>(state.range(1)));
}

// The same with the divergence guard off: the difference is what the guard costs.
template <class Scalar>
void bm_bank_unguarded(benchmark::State& state) {
  run_bank<Scalar>(state, paper_stream(), static_cast<std::size_t>(state.range(0)), static_cast<std::size_t>(state.range(1)),
                   false);
}

// Arguments: active features, change rate in percent.
// The full pass (follow_changes off: the step before issue 14) on its own, like bank/.
template <class Scalar>
void bm_bank_full_pass(benchmark::State& state) {
  run_bank<Scalar>(state, paper_stream(), static_cast<std::size_t>(state.range(0)), static_cast<std::size_t>(state.range(1)),
                   true, false);
}

template <class Scalar>
void bm_bank_active(benchmark::State& state) {
  const auto active = static_cast<std::size_t>(state.range(0));
  run_bank<Scalar>(state, stream_with_change_rate(active, static_cast<double>(state.range(1)) / 100.0, 257),
                   cb::paper_gvf_count, 1);
}

template <class Scalar>
void bm_textbook(benchmark::State& state) {
  const auto& stream = paper_stream();
  const std::size_t p = cb::paper_gvf_count;
  nexting::testing::basic_reference_td_lambda<Scalar> reference(cb::paper_feature_count,
                                                                std::vector<double>(p, cb::paper_lambda),
                                                                cb::paper_td_lambda().alpha);
  std::vector<double> gammas(p), r(p, 0.5);
  for (std::size_t i = 0; i < p; ++i) gammas[i] = cb::paper_gammas[i % 4];
  step_timer timer;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t++ % (stream.size() - 1);
    timer.time([&] { reference.step(stream[k], stream[k + 1], r, gammas); });
    benchmark::DoNotOptimize(reference.predictions().data());
  }
  timer.report(state);
}

/// The least an exact step must touch: the P weights of each feature of φ_{t+1} are read (for
/// φ_{t+1}ᵀθ) and those of each feature of φ_t are read and written (θ's change lies there), once.
template <class Scalar>
void bm_bound(benchmark::State& state) {
  const auto& stream = paper_stream();
  const auto p = static_cast<Eigen::Index>(cb::paper_gvf_count);
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> theta =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(p, static_cast<Eigen::Index>(cb::paper_feature_count));
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sums(p), change = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Constant(p, 1e-6f);
  step_timer timer;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t++ % (stream.size() - 1);
    timer.time([&] {
      sums.setZero();
      for (auto j : stream[k + 1]) sums += theta.col(j);
      for (auto j : stream[k]) theta.col(j) += change;
      change = sums * Scalar(1e-9);
    });
    benchmark::DoNotOptimize(sums.data());
  }
  timer.report(state);
}

/// The least a gradient-TD step must touch: θ read at φ_t ∪ φ_{t+1} and written at both (the trace's
/// change at φ_t, the correction at φ_{t+1}), and w read and written at φ_t, each once.
template <class Scalar>
void bm_bound_gradient(benchmark::State& state) {
  const auto& stream = paper_stream();
  const auto p = static_cast<Eigen::Index>(cb::paper_gvf_count), n = static_cast<Eigen::Index>(cb::paper_feature_count);
  using matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  matrix theta = matrix::Zero(p, n), w = matrix::Zero(p, n);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sums(p), w_sums(p),
      change = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Constant(p, Scalar(1e-6));
  step_timer timer;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t++ % (stream.size() - 1);
    timer.time([&] {
      sums.setZero();
      w_sums.setZero();
      for (auto j : stream[k]) {
        theta.col(j) += change;
        w.col(j) += change;
        sums += theta.col(j);
        w_sums += w.col(j);
      }
      for (auto j : stream[k + 1]) {
        if (!stream[k].contains(j)) sums += theta.col(j);
        theta.col(j) -= change;
      }
      change = (sums + w_sums) * Scalar(1e-9);
    });
    benchmark::DoNotOptimize(sums.data());
  }
  timer.report(state);
}

/// The least a change-following step must touch: the P weights of each feature that leaves (φ_t ∖ φ_{t+1})
/// or enters (φ_{t+1} ∖ φ_t) read and written once, plus the O(P) vectors of S and C. A leaving column and
/// an entering one go through one loop, so that S (in double) takes their difference in one update, as
/// the bank's visits do (bank_core::pass_leaving_and_joining): the bound stays the least a step can do.
template <class Scalar>
class change_bound {
 public:
  explicit change_bound(std::size_t gvfs = cb::paper_gvf_count)
      : rows_(static_cast<Eigen::Index>(gvfs)),
        theta_(Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(rows_, static_cast<Eigen::Index>(cb::paper_feature_count))),
        sum_(Eigen::VectorXd::Zero(rows_)), offset_(Eigen::VectorXd::Zero(rows_)), offset_now_(rows_), sums_(rows_) {
    leaving_.reserve(cb::paper_feature_count);
    entering_.reserve(cb::paper_feature_count);
  }
  void step(const sparse_features& phi, const sparse_features& phi_next) {
    offset_ += sum_ * 1e-12;
    offset_now_ = offset_.template cast<Scalar>();
    leaving_.clear();
    entering_.clear();
    for (auto j : phi)
      if (!phi_next.contains(j)) leaving_.push_back(theta_.col(j).data());
    for (auto j : phi_next)
      if (!phi.contains(j)) entering_.push_back(theta_.col(j).data());
    // One read and one write of each changed column (the bank's visits are fused the same way).
    const Eigen::Index rows = rows_;
    double* sum = sum_.data();
    const Scalar* c = offset_now_.data();
    const std::size_t pairs = std::min(leaving_.size(), entering_.size());
    for (std::size_t k = 0; k < pairs; ++k) {
      Scalar* out = leaving_[k];
      Scalar* in = entering_[k];
      for (Eigen::Index i = 0; i < rows; ++i) {
        const Scalar x = out[i], y = in[i] + c[i];
        out[i] = x - c[i];
        in[i] = y;
        sum[i] += static_cast<double>(y) - static_cast<double>(x);
      }
    }
    for (std::size_t k = pairs; k < leaving_.size(); ++k) {
      Scalar* column = leaving_[k];
      for (Eigen::Index i = 0; i < rows; ++i) {
        const Scalar x = column[i];
        sum[i] -= static_cast<double>(x);
        column[i] = x - c[i];
      }
    }
    for (std::size_t k = pairs; k < entering_.size(); ++k) {
      Scalar* column = entering_[k];
      for (Eigen::Index i = 0; i < rows; ++i) {
        const Scalar x = column[i] + c[i];
        column[i] = x;
        sum[i] += static_cast<double>(x);
      }
    }
    sums_ = (sum_ - 457.0 * offset_).template cast<Scalar>();
    benchmark::DoNotOptimize(sums_.data());
  }

 private:
  Eigen::Index rows_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> theta_;
  Eigen::VectorXd sum_, offset_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> offset_now_, sums_;
  std::vector<Scalar*> leaving_, entering_;
};

template <class Scalar>
void run_change_bound(benchmark::State& state, const std::vector<sparse_features>& stream) {
  change_bound<Scalar> bound;
  step_timer timer;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t++ % (stream.size() - 1);
    timer.time([&] { bound.step(stream[k], stream[k + 1]); });
  }
  timer.report(state);
  state.counters["change_rate"] = change_rate(stream);
}
template <class Scalar>
void bm_change_bound(benchmark::State& state) {
  run_change_bound<Scalar>(state, paper_stream());
}
template <class Scalar>
void bm_change_bound_rate(benchmark::State& state) {
  run_change_bound<Scalar>(state, stream_with_change_rate(457, static_cast<double>(state.range(0)) / 100.0, 257));
}

/// The change-following step against its lower bound, alternating step by step on the simulator's stream,
/// one thread each: the ratio of their per-step medians (the target: within 1.5x). At the paper's
/// size (P = 2160), and at P = 100,000, where the columns are most of a step.
template <class Scalar>
void bm_following_vs_bound(benchmark::State& state) {
  const auto& stream = paper_stream();
  const auto p = static_cast<std::size_t>(state.range(0));
  nexting::learner_bank<Scalar> bank(cb::paper_feature_count, paper_groups(), round_robin(p), cb::paper_td_lambda());
  change_bound<Scalar> bound(p);
  const auto ring = cumulant_ring<Scalar>(p);
  for (std::size_t t = 0; t + 1 < warm_up_steps(p); ++t) {
    bank.step(stream[t], stream[t + 1], ring[t % ring.size()]);
    bound.step(stream[t], stream[t + 1]);
  }
  step_timer mine, reference;
  std::size_t t = 0;
  double visited = 0, visit_folds = 0, background_folds = 0;
  for (auto _ : state) {
    const std::size_t k = t % (stream.size() - 1);
    const auto step_bank = [&] { bank.step(stream[k], stream[k + 1], ring[t % ring.size()]); };
    const auto step_bound = [&] { bound.step(stream[k], stream[k + 1]); };
    time_in_turns(t++, mine, step_bank, reference, step_bound);
    const auto work = bank.last_step_work();
    visited += static_cast<double>(work.visited_columns);
    visit_folds += static_cast<double>(work.visit_folds);
    background_folds += static_cast<double>(work.background_folds);
  }
  // What the bank writes beside the changed columns: the folds of ended epochs, each one trace group's
  // slice of a column (a quarter here), in the visits and in the background; and how many of the
  // features that leave φ come back within 10 and 100 steps, which is what lets most folds wait.
  const auto steps = static_cast<double>(std::max<std::size_t>(t, 1));
  state.counters["visited_columns"] = visited / steps;
  state.counters["visit_folds"] = visit_folds / steps;
  state.counters["background_folds"] = background_folds / steps;
  state.counters["back_within_10"] = share_back_within(stream, 10);
  state.counters["back_within_100"] = share_back_within(stream, 100);
  const double p50 = mine.median(), bound_p50 = reference.median();
  state.counters["following_p50_us"] = p50;
  state.counters["bound_p50_us"] = bound_p50;
  state.counters["ratio"] = p50 / bound_p50;
  state.counters["change_rate"] = change_rate(stream);
}

template <class Learner>
Learner paper_parameters() {
  Learner params;
  params.alpha = cb::paper_td_lambda().alpha;
  if constexpr (Learner::two_weight_vectors) params.beta = params.alpha / 10;
  return params;
}

/// Two banks of the paper's size on the simulator's stream (on-policy), warmed up over 200 steps, then
/// stepped in turns for the benchmark's iterations: each one's per-step median (µs).
template <class Scalar, class A, class B>
std::pair<double, double> alternate_on_paper_stream(benchmark::State& state, A& a, B& b) {
  const auto& stream = paper_stream();
  const auto ring = cumulant_ring<Scalar>(a.size());
  for (std::size_t t = 0; t + 1 < 200; ++t) {
    a.step(stream[t], stream[t + 1], ring[t % ring.size()]);
    b.step(stream[t], stream[t + 1], ring[t % ring.size()]);
  }
  step_timer a_timer, b_timer;
  std::size_t t = 0;
  for (auto _ : state) {
    const std::size_t k = t % (stream.size() - 1);
    const auto& r = ring[t % ring.size()];
    const auto step_a = [&] { a.step(stream[k], stream[k + 1], r); };
    const auto step_b = [&] { b.step(stream[k], stream[k + 1], r); };
    time_in_turns(t++, a_timer, step_a, b_timer, step_b);
    benchmark::DoNotOptimize(a.predictions().data());
  }
  return {a_timer.median(), b_timer.median()};
}

/// One learner's step at the paper's size against TD(λ)'s, alternating step by step on the same stream
/// (on-policy, ρ = 1), so that the machine's drift falls on both; the counters are each one's per-step
/// median and their ratio. TDC gets λ = 0, the others the paper's λ. `follow_changes` applies to both, so
/// that the ratio compares the learning rules within one scheme.
template <class Scalar, class Learner, bool follow_changes>
void bm_learner_vs_td(benchmark::State& state) {
  const std::size_t p = cb::paper_gvf_count;
  auto groups = paper_groups();
  if constexpr (std::is_same_v<Learner, nexting::tdc>)
    for (auto& g : groups) g.lambda = 0.0;
  const nexting::bank_options options = follow_changes ? nexting::bank_options{} : full_pass_options();
  nexting::learner_bank<Scalar> td(cb::paper_feature_count, paper_groups(), round_robin(p), cb::paper_td_lambda(), options);
  nexting::learner_bank<Scalar, Learner> other(cb::paper_feature_count, groups, round_robin(p),
                                               paper_parameters<Learner>(), options);
  const auto [p50, td_p50] = alternate_on_paper_stream<Scalar>(state, other, td);
  state.counters["learner_p50_us"] = p50;
  state.counters["td_p50_us"] = td_p50;
  state.counters["ratio"] = p50 / td_p50;
  state.counters["target"] = Learner::two_weight_vectors ? 2.2 : 1.3;
  state.counters["following"] = follow_changes;
}

/// One learner's change-following step against its own full pass at the paper's size, alternating step
/// by step on the simulator's stream (on-policy): how much the scheme gives each learner.
template <class Scalar, class Learner>
void bm_learner_following_vs_full(benchmark::State& state) {
  const auto& stream = paper_stream();
  const std::size_t p = cb::paper_gvf_count;
  auto groups = paper_groups();
  if constexpr (std::is_same_v<Learner, nexting::tdc>)
    for (auto& g : groups) g.lambda = 0.0;
  nexting::learner_bank<Scalar, Learner> a(cb::paper_feature_count, groups, round_robin(p), paper_parameters<Learner>()),
      b(cb::paper_feature_count, groups, round_robin(p), paper_parameters<Learner>(), full_pass_options());
  const auto [following_p50, full_p50] = alternate_on_paper_stream<Scalar>(state, a, b);
  state.counters["following_p50_us"] = following_p50;
  state.counters["full_p50_us"] = full_p50;
  state.counters["speedup"] = full_p50 / following_p50;
  state.counters["change_rate"] = change_rate(stream);
}

/// 1,024 consecutive raw observations of the pen simulator, after 1,000 steps of warm-up.
const std::vector<Eigen::VectorXd>& paper_observations() {
  static const std::vector<Eigen::VectorXd> rows = [] {
    cb::pen_simulator sim(1);
    std::vector<Eigen::VectorXd> out;
    for (int t = 0; t < 1000 + 1024; ++t) {
      sim.step();
      if (t >= 1000) out.push_back(sim.sensors());
    }
    return out;
  }();
  return rows;
}

/// One Critterbot observation to φ with the paper's tile coder.
void bm_tile_coder(benchmark::State& state) {
  nexting::tile_coder coder = cb::make_tile_coder(1);
  const auto& rows = paper_observations();
  sparse_features phi(coder.dimension());
  std::size_t t = 0;
  for (auto _ : state) {
    coder.encode(rows[t++ % rows.size()], phi);
    benchmark::DoNotOptimize(phi.active().data());
  }
}

/// The whole step at the paper's size through the pipeline (encode, the 2161 questions, TD(λ)), against
/// the same step wired by hand with each part on its checked path, as before the pipeline. The two
/// alternate step by step on the same observations, so that the machine's drift falls on both; the
/// counters are each one's per-step median and their ratio.
template <class Scalar>
void bm_pipeline_vs_hand_wired(benchmark::State& state) {
  const auto& rows = paper_observations();
  cb::nexting_pipeline<Scalar> pipeline = cb::make_paper_pipeline<Scalar>(1);
  nexting::tile_coder coder = cb::make_tile_coder(1);
  const cb::nexting_horde questions = cb::make_paper_horde(cb::choose_feature_targets(coder.dimension(), 1));
  nexting::learner_bank<Scalar> bank(questions.feature_dimension(), questions.trace_groups(), questions.group_of(),
                                     cb::paper_td_lambda());
  sparse_features phi, phi_next;
  typename nexting::learner_bank<Scalar>::vector r, gammas;
  pipeline.start(rows[0]);
  coder.encode(rows[0], phi);
  step_timer composed, by_hand;
  std::size_t t = 1;
  for (auto _ : state) {
    const Eigen::VectorXd& x = rows[t++ % rows.size()];
    const auto hand_wired = [&] {
      coder.encode(x, phi_next);
      questions.evaluate(nexting::observation{x, coder.scaled(), phi_next}, r, gammas);
      bank.step(phi, phi_next, r, gammas);
      std::swap(phi, phi_next);
    };
    time_in_turns(t, composed, [&] { pipeline.step(x); }, by_hand, hand_wired);
  }
  if (!(pipeline.predictions() == bank.predictions())) state.SkipWithError("the pipeline and the hand-wired loop differ");
  const double p50 = composed.median(), reference = by_hand.median();
  state.counters["pipeline_p50_us"] = p50;
  state.counters["hand_wired_p50_us"] = reference;
  state.counters["ratio"] = p50 / reference;
}

/// The machine's memory bandwidth for the bank's access pattern: read one 256 MiB array and
/// read-modify-write another (bytes_per_second counts every byte read or written).
void bm_memory_bandwidth(benchmark::State& state) {
  const std::size_t count = std::size_t{64} << 20;  // floats: 256 MiB per array
  Eigen::VectorXf read = Eigen::VectorXf::Constant(static_cast<Eigen::Index>(count), 1.0f);
  Eigen::VectorXf update = Eigen::VectorXf::Zero(static_cast<Eigen::Index>(count));
  for (auto _ : state) {
    update += 1e-3f * read;
    benchmark::DoNotOptimize(update.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(3 * count * sizeof(float)));
}

void bm_simulator_step(benchmark::State& state) {
  cb::pen_simulator sim(1);
  for (auto _ : state) benchmark::DoNotOptimize(sim.step().data());
}

}  // namespace

// The paper's size, both precisions, one thread and two.
// Arguments: P, threads.
BENCHMARK_TEMPLATE(bm_bank, float)->Name("bank/float")->Args({2160, 1})->Args({2160, 2})
    ->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_bank, double)->Name("bank/double")->Args({2160, 1})->Args({2160, 2})
    ->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_bank_full_pass, float)->Name("bank_full_pass/float")->Args({2160, 1})->Args({100000, 2})
    ->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_bank_unguarded, float)->Name("bank_unguarded/float")->Args({2160, 1})
    ->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_bound, float)->Name("bound/float")->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_bound, double)->Name("bound/double")->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_textbook, float)->Name("textbook/float")->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(bm_textbook, double)->Name("textbook/double")->Unit(benchmark::kMicrosecond)->MinTime(2.0);
// Everything else in the step loop.
BENCHMARK_TEMPLATE(bm_bound_gradient, float)->Name("bound_gradient/float")->Unit(benchmark::kMicrosecond)->MinTime(1.0);
// Every other learner of the list (nexting/learn/learners.hpp) beside TD(λ), float, one thread, with the
// change-following step and with the full pass; each iteration is two steps. Then each learner's
// change-following step against its full pass.
const bool learner_benchmarks_registered = [] {
  nexting::for_each_learner([](const auto& entry) {
    using Learner = typename std::decay_t<decltype(entry)>::type;
    const std::string name(entry.name);
    if constexpr (!std::is_same_v<Learner, nexting::td_lambda>) {
      benchmark::RegisterBenchmark(("learner_vs_td/" + name).c_str(), bm_learner_vs_td<float, Learner, true>)
          ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
      benchmark::RegisterBenchmark(("learner_vs_td_full_pass/" + name).c_str(), bm_learner_vs_td<float, Learner, false>)
          ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
    }
    benchmark::RegisterBenchmark(("learner_following_vs_full/" + name).c_str(), bm_learner_following_vs_full<float, Learner>)
        ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
  });
  return true;
}();
// The change-following step against the full pass (float), on the simulator's stream and at set change
// rates; each iteration is two steps. Then its lower bound, on the same streams.
BENCHMARK_TEMPLATE(bm_following_vs_full, float)->Name("following_vs_full/float")->Args({2160, 1})->Args({100000, 2})
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(bm_following_change_rate, float)->Name("following_change_rate/float")
    ->Arg(0)->Arg(5)->Arg(15)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_change_bound, float)->Name("change_bound/float")->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_TEMPLATE(bm_following_vs_bound, float)->Name("following_vs_bound/float")->Arg(2160)->Arg(100000)
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(bm_change_bound_rate, float)->Name("change_bound_rate/float")
    ->Arg(0)->Arg(5)->Arg(15)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(bm_tile_coder)->Name("tile_coder/critterbot")
    ->Unit(benchmark::kMicrosecond)->MinTime(0.5);
// The composed step against the hand-wired one (float, then double); each iteration is two steps.
BENCHMARK_TEMPLATE(bm_pipeline_vs_hand_wired, float)->Name("pipeline_vs_hand_wired/float")
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(bm_pipeline_vs_hand_wired, double)->Name("pipeline_vs_hand_wired/double")
    ->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(bm_simulator_step)->Name("simulator/step")->Unit(benchmark::kMicrosecond);
BENCHMARK(bm_memory_bandwidth)->Name("memory/bandwidth")->Unit(benchmark::kMillisecond)->MinTime(1.0);
// How the cost grows with the active count (P = 2160) and with P (n = 6065, 457 active).
BENCHMARK_TEMPLATE(bm_bank_active, float)->Name("bank_active/float")
    ->ArgsProduct({{57, 114, 228, 457, 914}, {0, 5, 15, 50, 100}})->Unit(benchmark::kMicrosecond)->MinTime(0.5);
// 500,000 GVFs at 10 Hz over about 600 steps, enough for a p99 (the sweep below times only a few dozen).
BENCHMARK_TEMPLATE(bm_bank, float)->Name("bank_10hz/float")->Args({500000, 2})->Unit(benchmark::kMillisecond)
    ->MinTime(30.0);
BENCHMARK_TEMPLATE(bm_bank, float)->Name("bank_scale/float")->Args({2160, 2})->Args({21600, 2})->Args({100000, 2})
    ->Args({500000, 2})->Args({600000, 2})->Args({100000, 1})->Unit(benchmark::kMillisecond)->MinTime(3.0);

BENCHMARK_MAIN();
