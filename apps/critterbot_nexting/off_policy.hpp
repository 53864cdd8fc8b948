#pragma once
// The main job's off-policy Horde (--off-policy): the pen's light and IR-distance sensors predicted at
// γ = 0.8 and 0.95 under three target policies other than the behaviour, learned from the behaviour's
// one stream by GTD(λ), TDC, off-policy TD(λ) with ρ-weighted traces and emphatic TD(λ), and compared with
// the truth:
// at a few hundred sampled times the simulator's state is copied and each target policy rolled out
// (critterbot/pen_policies.hpp), which gives each question's true value with its standard error.
//
// The target policies are the behaviour's own family (the wall-following rule with exploration q) with
// q = 0, 0.1 and 0.15 against the behaviour's p = 0.05, so that ρ stays at most q/p = 3 and the behaviour
// takes their actions on almost every step. λ is 0.7: with these ρ a trace's variance stays bounded at
// γ = 0.95 (E[ρ²](γλ)² < 1), which λ = 0.9 would not keep for larger q. The step size is half the
// paper's, α = 0.05/|φ| (β = α/10): of the choices measured in docs/experiment.md it gave GTD(λ) the most
// questions within its target. The Horde has its own tile coder (off_policy_coder, below): the paper's,
// plus tilings that the far, slowly varying IR readings need.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/critterbot/pen_policies.hpp>
#include <nexting/io/npy.hpp>
#include <nexting/nexting.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace critterbot_nexting {

namespace cb = nexting::critterbot;

/// What the off-policy Horde asks, and how it is learned and checked.
struct off_policy_design {
  static constexpr double exploration[3] = {0.0, 0.1, 0.15};
  static constexpr const char* policy_names[3] = {"no exploration", "explore 10%", "explore 15%"};
  static constexpr double gammas[2] = {0.8, 0.95};
  static constexpr double lambda = 0.7;
  static constexpr std::size_t rollouts = 24;
  static constexpr std::size_t horizon = 135;  // 0.95^135 < 0.001
  /// The target is judged over the last 30 minutes (18,000 steps, or the last quarter of a shorter run),
  /// where the sampled times are denser: a truth that hardly varies (IRDistance3 at γ = 0.95) needs a few
  /// hundred of them for its spread, and so the best constant's error, to be measured to a few percent.
  static constexpr long window_steps = 18000;
  static long window_start(long steps) { return std::max(steps - window_steps, steps * 3 / 4); }
  /// Light0-3 and IRDistance0-9.
  static std::vector<std::size_t> sensors() {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < 4; ++k) out.push_back(cb::index::light + k);
    for (std::size_t k = 0; k < 10; ++k) out.push_back(cb::index::ir_distance + k);
    return out;
  }
  /// GVF i: policy i / 28, γ (i / 14) % 2, sensor i % 14.
  static std::size_t gvf_count() { return 3 * 2 * sensors().size(); }
};

using off_policy_question = nexting::gvf<nexting::scaled_sensor_cumulant, nexting::constant_gamma,
                                         nexting::target_policy<cb::exploring_rule>>;
using off_policy_horde = nexting::horde<off_policy_question>;

/// The off-policy Horde's inputs: the 53 readings, then each IR distance as 1 / (reading + 5), which
/// grows with the distance to the wall (the sensor reads about 17/(d + offset)): the far readings, 3-10
/// of 255 counts, that the paper's tiles of about 36 counts cannot tell apart, get tiles of their own.
struct off_policy_inputs {
  static constexpr std::size_t count = cb::sensor_count + 10;
  static constexpr std::size_t inverse_ir = cb::sensor_count;  // the first of the ten
  /// out (count values) from the 53 raw readings.
  static void fill(const Eigen::VectorXd& raw, Eigen::VectorXd& out) {
    out.resize(static_cast<Eigen::Index>(count));
    out.head(static_cast<Eigen::Index>(cb::sensor_count)) = raw;
    for (std::size_t k = 0; k < 10; ++k)
      out[static_cast<Eigen::Index>(inverse_ir + k)] = 1.0 / (raw[static_cast<Eigen::Index>(cb::index::ir_distance + k)] + 5.0);
  }
};

/// The paper's tile coder, plus: the inverse IR distances tiled as the paper tiles the readings (strips,
/// and joints of neighbouring pairs), and joint tilings of the heading (MagX) with each IR distance and
/// each light sensor. MagX and MagZ are scaled from the range that the pen's headings cover (449-793 and
/// 379-493 of 1023 counts over a run). Measured against the paper's coder alone over six seeds
/// (docs/experiment.md), GTD(λ)'s worst question gained 0.1-0.3x and its median 0.7-1.2x.
inline nexting::tile_coder off_policy_coder(std::uint64_t seed) {
  using nexting::tiling_spec;
  auto ranges = cb::sensor_ranges();
  const std::size_t mag_x = cb::index::mag;
  ranges[mag_x] = {440, 800};
  ranges[mag_x + 2] = {370, 500};
  for (std::size_t k = 0; k < 10; ++k) ranges.push_back({0.0, 0.2});
  auto layout = cb::paper_layout();
  std::vector<std::size_t> inverse;
  std::vector<std::array<std::size_t, 2>> next_pairs, skip_pairs, heading_ir, heading_light;
  for (std::size_t k = 0; k < 10; ++k) {
    inverse.push_back(off_policy_inputs::inverse_ir + k);
    next_pairs.push_back({off_policy_inputs::inverse_ir + k, off_policy_inputs::inverse_ir + (k + 1) % 10});
    skip_pairs.push_back({off_policy_inputs::inverse_ir + k, off_policy_inputs::inverse_ir + (k + 2) % 10});
    heading_ir.push_back({mag_x, cb::index::ir_distance + k});
  }
  for (std::size_t k = 0; k < 4; ++k) heading_light.push_back({mag_x, cb::index::light + k});
  layout.push_back(tiling_spec::strip(8, 8, inverse));
  layout.push_back(tiling_spec::joint(4, 4, next_pairs));
  layout.push_back(tiling_spec::joint(4, 4, skip_pairs));
  layout.push_back(tiling_spec::joint(8, 4, heading_ir));
  layout.push_back(tiling_spec::joint(8, 4, heading_light));
  nexting::tile_coder_options options;
  options.seed = seed;
  options.bias = true;
  return nexting::tile_coder(std::move(ranges), std::move(layout), options);
}

inline off_policy_horde make_off_policy_horde(double lambda, std::size_t feature_count) {
  off_policy_horde h(off_policy_inputs::count, feature_count);
  const auto sensors = off_policy_design::sensors();
  for (std::size_t q = 0; q < 3; ++q)
    for (double gamma : off_policy_design::gammas)
      for (std::size_t s : sensors)
        h.add(off_policy_question{{s}, {gamma}, lambda,
                                  {off_policy_design::policy_names[q], cb::exploring_rule{off_policy_design::exploration[q]}}});
  return h;
}

/// One learner of the off-policy Horde, as a pipeline; off-policy TD(λ) may diverge, which ends its run.
template <class Pipeline>
struct off_policy_learner {
  off_policy_learner(std::string n, Pipeline p) : name(std::move(n)), pipeline(std::move(p)) {}
  std::string name;
  Pipeline pipeline;
  long diverged_at = -1;  // the step, or -1
  std::vector<float> at_samples;  // S × P predictions v_t at the sampled times
};

template <class Scalar>
class off_policy_experiment {
 public:
  using coder_type = nexting::tile_coder;
  using gtd_pipeline = nexting::pipeline<coder_type, off_policy_horde, nexting::learner_bank<Scalar, nexting::gtd_lambda>>;
  using tdc_pipeline = nexting::pipeline<coder_type, off_policy_horde, nexting::learner_bank<Scalar, nexting::tdc>>;
  using td_pipeline = nexting::pipeline<coder_type, off_policy_horde, nexting::learner_bank<Scalar>>;
  using etd_pipeline =
      nexting::pipeline<coder_type, off_policy_horde, nexting::learner_bank<Scalar, nexting::emphatic_td_lambda>>;

  /// The sampled times: `samples` spread evenly over the steps before the target's window, and as many
  /// again over the window (at most one per 10 steps in each).
  off_policy_experiment(std::uint64_t seed, long steps, std::size_t samples)
      : off_policy_experiment(off_policy_coder(seed), steps, samples) {}

 private:
  off_policy_experiment(const coder_type& coder, long steps, std::size_t samples)
      : gtd_{"GTD(lambda)", gtd_pipeline(coder, make_off_policy_horde(off_policy_design::lambda, coder.dimension()), gtd(coder))},
        tdc_{"TDC", tdc_pipeline(coder, make_off_policy_horde(0.0, coder.dimension()), tdc(coder))},
        td_{"off-policy TD(lambda)", td_pipeline(coder, make_off_policy_horde(off_policy_design::lambda, coder.dimension()),
                                                 nexting::td_lambda{alpha(coder)})},
        etd_{"ETD(lambda)", etd_pipeline(coder, make_off_policy_horde(off_policy_design::lambda, coder.dimension()),
                                         etd(coder))},
        ranges_(cb::sensor_ranges()),
        sensors_(off_policy_design::sensors()),
        window_start_(off_policy_design::window_start(steps)) {
    const long before = std::max<long>(1, std::min<long>(static_cast<long>(samples), window_start_ / 10));
    const long within = std::max<long>(1, std::min<long>(static_cast<long>(samples), (steps - window_start_) / 10));
    for (long k = 1; k <= before; ++k) sample_times_.push_back(window_start_ * k / (before + 1));
    for (long k = 0; k < within; ++k) sample_times_.push_back(window_start_ + (steps - window_start_) * k / within);
  }

 public:
  void start(const Eigen::VectorXd& raw) {
    off_policy_inputs::fill(raw, inputs_);
    gtd_.pipeline.start(inputs_);
    tdc_.pipeline.start(inputs_);
    td_.pipeline.start(inputs_);
    etd_.pipeline.start(inputs_);
  }

  /// Before step t (the simulator at s_t): at a sampled time, the truth of every question and each
  /// learner's prediction v_t.
  void before_step(long t, const cb::pen_simulator& sim) {
    if (next_sample_ >= sample_times_.size() || sample_times_[next_sample_] != t) return;
    ++next_sample_;
    times_.push_back(t);
    const auto cumulants = [&](const Eigen::VectorXd& raw, Eigen::VectorXd& out) {
      out.resize(static_cast<Eigen::Index>(2 * sensors_.size()));
      for (std::size_t g = 0; g < 2; ++g)
        for (std::size_t k = 0; k < sensors_.size(); ++k) {
          std::uint64_t ignored = 0;
          out[static_cast<Eigen::Index>(g * sensors_.size() + k)] =
              nexting::to_unit_interval(raw[static_cast<Eigen::Index>(sensors_[k])], ranges_[sensors_[k]], ignored);
        }
    };
    std::vector<double> gammas;
    for (double gamma : off_policy_design::gammas) gammas.insert(gammas.end(), sensors_.size(), gamma);
    for (std::size_t q = 0; q < 3; ++q) {
      const auto estimates = cb::monte_carlo_returns(sim, cb::exploring_rule{off_policy_design::exploration[q]}, cumulants,
                                                     gammas, off_policy_design::rollouts, off_policy_design::horizon,
                                                     1000003u * static_cast<std::uint64_t>(t) + q);
      for (const auto& e : estimates) {
        truth_.push_back(static_cast<float>(e.mean));
        truth_se_.push_back(static_cast<float>(e.standard_error));
      }
    }
    record(gtd_);
    record(tdc_);
    record(td_);
    record(etd_);
  }

  /// Step t with the behaviour's action a_t and μ(a_t|s_t), to the next raw readings.
  void step(long t, const Eigen::VectorXd& raw, const nexting::behaviour_action& taken) {
    off_policy_inputs::fill(raw, inputs_);
    step_one(gtd_, t, inputs_, taken);
    step_one(tdc_, t, inputs_, taken);
    step_one(td_, t, inputs_, taken);
    step_one(etd_, t, inputs_, taken);
    const auto& rhos = gtd_.pipeline.rhos();
    for (std::size_t g = 0; g < rho_positive_.size(); ++g) rho_positive_[g] += rhos[static_cast<Eigen::Index>(g)] > 0;
    ++steps_;
  }

  /// off_policy/: the sampled times, the truth and its standard error (S × P), each learner's predictions
  /// (S × P) and summary.json; returns the report's section (its figures named from the run folder).
  std::string write(const std::filesystem::path& folder) const {
    std::filesystem::create_directories(folder);
    const std::size_t s = times_.size(), p = off_policy_design::gvf_count();
    nexting::io::write_npy((folder / "times.npy").string(), std::vector<double>(times_.begin(), times_.end()), {s});
    nexting::io::write_npy((folder / "truth.npy").string(), truth_, {s, p});
    nexting::io::write_npy((folder / "truth_se.npy").string(), truth_se_, {s, p});
    nexting::io::write_npy((folder / "gtd.npy").string(), gtd_.at_samples, {s, p});
    nexting::io::write_npy((folder / "tdc.npy").string(), tdc_.at_samples, {s, p});
    nexting::io::write_npy((folder / "td.npy").string(), td_.at_samples, {s, p});
    nexting::io::write_npy((folder / "etd.npy").string(), etd_.at_samples, {s, p});
    nlohmann::json summary;
    std::ostringstream md;
    const long window_start = window_start_;
    const std::size_t active = gtd_.pipeline.coder().active_count();
    md << "## Off-policy Horde (--off-policy)\n\n"
       << "84 questions: Light0-3 and IRDistance0-9 (scaled to [0, 1]) at gamma 0.8 and 0.95, under three target "
          "policies of the behaviour's family (the wall-following rule with exploration q = 0, 0.1, 0.15; the "
          "behaviour has p = 0.05), lambda = 0.7 (TDC: 0), alpha = 0.05 / "
       << active << " (the active features of its tile coder: the paper's and " << active - cb::paper_active_count
       << " more), beta = alpha / 10. The truth: at "
       << s << " sampled times (half of them in the last 30 minutes), " << off_policy_design::rollouts << " roll-outs of each target policy from a copy "
       << "of the simulator's state, " << off_policy_design::horizon << " steps each. Normalised RMSE = RMSE x (1 - gamma), "
       << "over the sampled times from step " << window_start << " on (the last 30 minutes, or the last quarter of a "
       << "shorter run).\n\n";
    md << "| target policy | steps with rho > 0 |\n| --- | --- |\n";
    for (std::size_t g = 0; g < rho_positive_.size(); ++g) {
      const double share = steps_ > 0 ? static_cast<double>(rho_positive_[g]) / static_cast<double>(steps_) : 0.0;
      md << "| " << gtd_.pipeline.questions().policy_of_group(g) << " (gamma "
         << *gtd_.pipeline.questions().trace_groups()[g].constant_gamma << ") | " << share * 100 << "% |\n";
      summary["rho_positive_share"][gtd_.pipeline.questions().policy_of_group(g) + " gamma " +
                                    std::to_string(*gtd_.pipeline.questions().trace_groups()[g].constant_gamma)] = share;
    }
    md << "\n| learner | diverged | median nRMSE | median nRMSE of the best constant | questions at least 2x better than "
          "the constant (light, IR) |\n| --- | --- | --- | --- | --- |\n";
    const auto row = [&](const std::string& name, const std::vector<float>& at_samples, long diverged) {
      const auto errors = normalised_errors(at_samples, window_start);
      std::vector<double> mine, constant;
      std::size_t better = 0;
      for (const auto& e : errors) {
        mine.push_back(e.first);
        constant.push_back(e.second);
        better += e.first * 2 <= e.second;
      }
      md << "| " << name << " | " << (diverged < 0 ? std::string("no") : "at step " + std::to_string(diverged)) << " | "
         << median(mine) << " | " << median(constant) << " | " << better << " of " << errors.size() << " |\n";
      summary["learners"][name] = {{"diverged_at", diverged}, {"median_nrmse", median(mine)},
                                   {"median_constant_nrmse", median(constant)}, {"at_least_2x_better", better},
                                   {"questions", errors.size()}};
    };
    row(gtd_.name, gtd_.at_samples, gtd_.diverged_at);
    row(tdc_.name, tdc_.at_samples, tdc_.diverged_at);
    row(td_.name, td_.at_samples, td_.diverged_at);
    row(etd_.name, etd_.at_samples, etd_.diverged_at);
    md << "\n![Off-policy learning curves against the Monte Carlo truth](off_policy/off_policy_learning_curves.png)\n\n"
       << "![An off-policy prediction beside its Monte Carlo truth](off_policy/off_policy_light.png)\n\n";
    summary["sampled_times"] = s;
    summary["window_start_step"] = window_start;
    std::ofstream((folder / "summary.json").string()) << summary.dump(2) << "\n";
    return md.str();
  }

  const std::vector<long>& sample_times() const { return sample_times_; }

 private:
  static double alpha(const coder_type& coder) { return 0.05 / static_cast<double>(coder.active_count()); }
  static nexting::gtd_lambda gtd(const coder_type& coder) { return nexting::gtd_lambda(alpha(coder), alpha(coder) / 10); }
  static nexting::tdc tdc(const coder_type& coder) { return nexting::tdc(alpha(coder), alpha(coder) / 10); }
  /// ETD(λ)'s updates are weighted by the emphasis M_t, about (1 − λ)/(1 − γ) = 6 at γ = 0.95: its α is the
  /// others' over that, so that its steps are the same size.
  static nexting::emphatic_td_lambda etd(const coder_type& coder) {
    return nexting::emphatic_td_lambda(alpha(coder) * (1.0 - 0.95) / (1.0 - off_policy_design::lambda));
  }

  template <class Learner>
  void record(Learner& l) {
    const auto& v = l.pipeline.predictions();
    for (Eigen::Index i = 0; i < v.size(); ++i)
      l.at_samples.push_back(l.diverged_at < 0 ? static_cast<float>(v[i]) : std::nanf(""));
  }

  template <class Learner>
  static void step_one(Learner& l, long t, const Eigen::VectorXd& raw, const nexting::behaviour_action& taken) {
    if (l.diverged_at >= 0) return;
    try {
      l.pipeline.step(raw, taken);
    } catch (const nexting::divergence_error&) {
      l.diverged_at = t;
    }
  }

  /// For each question: (the learner's nRMSE, the best constant's) over the sampled times in the window.
  std::vector<std::pair<double, double>> normalised_errors(const std::vector<float>& predictions, long from) const {
    const std::size_t p = off_policy_design::gvf_count(), per_policy = 2 * sensors_.size();
    std::vector<std::pair<double, double>> out;
    for (std::size_t i = 0; i < p; ++i) {
      const double gamma = off_policy_design::gammas[(i % per_policy) / sensors_.size()];
      double sum = 0, sum_squares = 0, error = 0;
      std::size_t n = 0;
      for (std::size_t k = 0; k < times_.size(); ++k) {
        if (times_[k] < from) continue;
        const double truth = truth_[k * p + i], v = predictions[k * p + i];
        sum += truth;
        sum_squares += truth * truth;
        error += (v - truth) * (v - truth);
        ++n;
      }
      if (n == 0) continue;
      const double mean = sum / static_cast<double>(n);
      const double constant = std::sqrt(std::max(0.0, sum_squares / static_cast<double>(n) - mean * mean)) * (1 - gamma);
      out.emplace_back(std::sqrt(error / static_cast<double>(n)) * (1 - gamma), constant);
    }
    return out;
  }

  static double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }

  off_policy_learner<gtd_pipeline> gtd_;
  off_policy_learner<tdc_pipeline> tdc_;
  off_policy_learner<td_pipeline> td_;
  off_policy_learner<etd_pipeline> etd_;
  std::vector<nexting::input_range> ranges_;
  std::vector<std::size_t> sensors_;
  long window_start_;
  Eigen::VectorXd inputs_;  // this step's off_policy_inputs
  std::vector<long> sample_times_, times_;
  std::size_t next_sample_ = 0;
  std::vector<float> truth_, truth_se_;
  std::vector<std::uint64_t> rho_positive_ = std::vector<std::uint64_t>(6, 0);
  std::uint64_t steps_ = 0;
};

}  // namespace critterbot_nexting
