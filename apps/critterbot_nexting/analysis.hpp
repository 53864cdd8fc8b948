#pragma once
// The evaluation that runs during learning (the paper's Results): online learning curves of every
// GVF, as Horde's verifier computes them, and on the same data the comparison learners of figure 4
// for the 8-second Light0 prediction: TD(0), TD(1) and a bias-only learner.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <filesystem>
#include <nexting/critterbot/adapter.hpp>
#include <nexting/eval/learning_curve.hpp>
#include <nexting/eval/offline_optimum.hpp>
#include <nexting/eval/returns.hpp>
#include <nexting/io/npy.hpp>
#include <nexting/nexting.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "files.hpp"

namespace critterbot_nexting {

namespace cb = nexting::critterbot;

/// Five minutes of robot time per window of the learning curves.
inline constexpr std::size_t curve_window = 3000;
/// The shortest run that the evaluation accepts: two windows, plus the 8-s return's horizon (898 steps).
inline constexpr long minimum_evaluation_steps = 2 * curve_window + 1000;
/// The 8-second Light0 GVF, the paper's running example.
inline constexpr std::size_t light_8s = cb::sensor_gvf(cb::index::light, 3);

/// The range of each GVF's cumulant, for the learning curves' accuracy rule: normalised sensors and
/// feature components lie in [0, 1]; the power in [0, 3] (three motors, each at most 1).
inline std::vector<nexting::eval::signal_range> cumulant_ranges(std::size_t gvf_count) {
  std::vector<nexting::eval::signal_range> ranges(gvf_count, nexting::eval::signal_range{0.0, 1.0});
  if (gvf_count > cb::power_gvf) ranges[cb::power_gvf] = nexting::eval::signal_range{0.0, 3.0};
  return ranges;
}

/// The learning-curve verifier for every question of the horde, the same for TD(λ) and the optimum.
template <class Scalar>
nexting::eval::learning_curve<Scalar> make_gvf_curves(const cb::nexting_horde& questions) {
  return nexting::eval::learning_curve<Scalar>(nexting::eval::discounts_for(questions.trace_groups(), 0.95),
                                               questions.group_of(), cumulant_ranges(questions.size()),
                                               nexting::eval::learning_curve_options{curve_window, 1e-3});
}

template <class Scalar>
class online_analysis {
 public:
  using vector = typename nexting::learner_bank<Scalar>::vector;

  /// steps: how many the run will learn (its readings are reserved for, up to 200,000).
  online_analysis(const cb::nexting_horde& questions, std::size_t feature_dimension, std::size_t steps)
      : curves_(make_gvf_curves<Scalar>(questions)),
        td0_(feature_dimension, 1, nexting::trace_group::constant(0.9875, 0.0), cb::paper_td_lambda()),
        td1_(feature_dimension, 1, nexting::trace_group::constant(0.9875, 1.0), cb::paper_td_lambda()),
        bias_(1, 1, nexting::trace_group::constant(0.9875, cb::paper_lambda), nexting::td_lambda{0.1}),
        comparison_curves_({nexting::eval::discount::constant(0.9875)}, {0, 0, 0}, {},
                           nexting::eval::learning_curve_options{curve_window, 1e-3}),
        bias_phi_(1, {0}) {
    raws_.reserve((std::min<std::size_t>(steps, 200000) + 1) * cb::sensor_count);  // longer runs grow it
  }

  /// The observation at t = 0 (before the first step): raw and as the coder scaled it.
  void first_observation(const Eigen::VectorXd& raw) {
    keep(raw);
    previous_.setZero(static_cast<Eigen::Index>(cb::paper_gvf_count + 1));  // v_0 = 0: θ starts at zero
  }

  /// Called after each step of the pipeline, with the raw observation at t+1 it learned from.
  template <class Pipeline>
  void after_step(const Pipeline& p, const Eigen::VectorXd& raw_next) {
    keep(raw_next);
    const vector& r = p.cumulants();
    td_light_.push_back(static_cast<double>(previous_[light_8s]));
    td_power_.push_back(static_cast<double>(previous_[cb::power_gvf]));
    curves_.step(previous_, r, p.next_gammas());  // v_t against the returns from t
    previous_ = p.predictions();
    const Eigen::Matrix<Scalar, 1, 1> light(r[light_8s]);
    Eigen::Matrix<Scalar, 3, 1> v;
    v << td0_.predictions()[0], td1_.predictions()[0], bias_.predictions()[0];
    comparison_curves_.step(v, Eigen::Matrix<Scalar, 3, 1>::Constant(r[light_8s]));
    td0_.step(p.previous_features(), p.features(), light);
    td1_.step(p.previous_features(), p.features(), light);
    bias_.step(bias_phi_, bias_phi_, light);
  }

  const nexting::eval::learning_curve<Scalar>& curves() const { return curves_; }
  /// The steps learned, T, and the raw readings at t = 0..T (the evaluation recomputes the rest from them).
  std::size_t steps() const { return raws_.size() / cb::sensor_count - 1; }
  Eigen::Map<const Eigen::VectorXd> raw(std::size_t t) const {
    return {raws_.data() + t * cb::sensor_count, static_cast<Eigen::Index>(cb::sensor_count)};
  }
  const std::vector<double>& td_light() const { return td_light_; }
  const std::vector<double>& td_power() const { return td_power_; }
  const nexting::eval::learning_curve<Scalar>& comparison_curves() const { return comparison_curves_; }

  /// Writes the curves to folder/analysis: curves_tdlambda.npy (windows × 2160 normalised RMSE),
  /// curve_steps.npy (each window's end step) and comparison_curves.npy (windows × 3: TD(0), TD(1), bias).
  void write(const std::filesystem::path& analysis) const {
    const std::size_t windows = curves_.window_count();
    std::vector<double> all(windows * cb::paper_gvf_count), comparison(windows * 3), steps(windows);
    const auto rmse = curves_.normalised_rmse();
    const auto other = comparison_curves_.normalised_rmse();
    for (std::size_t w = 0; w < windows; ++w) {
      steps[w] = static_cast<double>(curves_.window_ends()[w]);
      for (std::size_t i = 0; i < cb::paper_gvf_count; ++i)
        all[w * cb::paper_gvf_count + i] = rmse(static_cast<Eigen::Index>(w), static_cast<Eigen::Index>(i));
      for (std::size_t k = 0; k < 3; ++k)
        comparison[w * 3 + k] = other(static_cast<Eigen::Index>(w), static_cast<Eigen::Index>(k));
    }
    nexting::io::write_npy((analysis / "curves_tdlambda.npy").string(), all, {windows, cb::paper_gvf_count});
    nexting::io::write_npy((analysis / "comparison_curves.npy").string(), comparison, {windows, 3});
    nexting::io::write_npy((analysis / "curve_steps.npy").string(), steps, {windows});
  }

 private:
  nexting::eval::learning_curve<Scalar> curves_;
  nexting::learner_bank<Scalar> td0_, td1_, bias_;
  nexting::eval::learning_curve<Scalar> comparison_curves_;
  nexting::sparse_features bias_phi_;
  std::vector<double> raws_;  // the raw readings, t = 0..T, 53 a step (51 MB for the paper's run)
  void keep(const Eigen::VectorXd& raw) { raws_.insert(raws_.end(), raw.data(), raw.data() + raw.size()); }
  vector previous_;                            // the pipeline's predictions before the last step
  std::vector<double> td_light_, td_power_;  // v_t of the 8-s Light0 and the power GVF, t = 0..T−1
};

/// The figures of the report, as computed after learning.
struct evaluation {
  long steps = 0, fitted_steps = 0;
  double ridge = 0.0, seconds_returns = 0.0, seconds_optimum = 0.0, seconds_replay = 0.0;
  double light_td = NAN, light_optimal = NAN, light_td0 = NAN, light_td1 = NAN, light_bias = NAN;
  double ratio_median = NAN, ratio_p90 = NAN;
  long ratio_count = 0, diverged = 0, non_finite_weights = 0, growing = 0;
  double final_span_minutes = 0.0;
};

inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5))];
}

/// After learning: the returns of every GVF, the offline optimum of equation 5 over the steps where every
/// return is defined, the optimum's predictions replayed through the same learning-curve verifier, and
/// the comparison of TD(λ) with it. Writes the series the figures need to folder/analysis.
template <class Scalar>
evaluation evaluate_run(const std::filesystem::path& analysis_dir, const online_analysis<Scalar>& online,
                        nexting::tile_coder coder, const cb::nexting_horde& questions,
                        const nexting::learner_bank<Scalar>& bank) {
  using clock = std::chrono::steady_clock;
  evaluation e;
  const std::size_t steps = online.steps(), p = bank.size(), n = coder.dimension();
  e.steps = static_cast<long>(steps);
  // φ_t, the scaled readings, the cumulants r_{t+1} and γ_{t+1} of every GVF, recomputed from the logged
  // raw readings at each pass: keeping them, or the T×P returns, would take 1.5 GB at the paper's size.
  struct recomputed {
    nexting::sparse_features phi;
    Eigen::VectorXd unit;
  };
  const auto encode = [&](std::size_t t, recomputed& out) {
    coder.encode(online.raw(t), out.phi);
    out.unit = coder.scaled();
  };
  Eigen::VectorXd r, g;
  Eigen::VectorXf r_float;  // the cumulants as the bank's float, as the returns were always computed from
  const auto evaluate_at = [&](std::size_t t, const recomputed& at) {  // r_t and γ_t from the readings at t
    questions.evaluate(nexting::observation{online.raw(t), at.unit, at.phi}, r, g);
    r_float = r.cast<float>();
  };

  // The returns (equation 1 and section 6), streamed: a forward pass for the tail rule, then a backward
  // pass that feeds equation 5's statistics at the steps where every return is defined.
  auto start = clock::now();
  nexting::eval::streamed_returns<float> returns(questions.group_of(), bank.group_count());
  std::vector<double> light(steps + 1), power_cumulant(steps), power_gamma(steps);
  recomputed now, next;
  encode(0, now);
  light[0] = now.unit[cb::index::light];
  for (std::size_t t = 0; t < steps; ++t) {
    encode(t + 1, next);
    light[t + 1] = next.unit[cb::index::light];
    evaluate_at(t + 1, next);
    returns.forward(r_float, g);
    power_cumulant[t] = r_float[cb::power_gvf];
    power_gamma[t] = g[static_cast<Eigen::Index>(bank.group_of(cb::power_gvf))];
  }
  const std::size_t light_2s = cb::sensor_gvf(cb::index::light, 2);
  std::vector<double> return_light_2s(steps), return_light_8s(steps), return_power(steps);
  nexting::eval::offline_accumulator accumulator(n, p);
  Eigen::VectorXd returns_t;
  std::size_t fitted = 0;
  clock::duration adding{};
  encode(steps, next);
  for (std::size_t t = steps; t-- > 0;) {
    encode(t, now);
    evaluate_at(t + 1, next);
    const bool all_defined = returns.backward(r_float, g, returns_t);
    const Eigen::VectorXf returns_float = returns_t.cast<float>();
    return_light_2s[t] = returns_float[static_cast<Eigen::Index>(light_2s)];
    return_light_8s[t] = returns_float[light_8s];
    return_power[t] = returns_float[cb::power_gvf];
    if (all_defined) {
      const auto before = clock::now();
      accumulator.add(now.phi, returns_float);
      adding += clock::now() - before;  // counted as the optimum's time, as before the passes were streamed
      ++fitted;
    }
    std::swap(now, next);
  }
  const nexting::eval::return_tails& tails = returns.tails();
  e.seconds_returns = std::chrono::duration<double>(clock::now() - start - adding).count();

  // Equation 5 for all P GVFs at once: its statistics were gathered in the backward pass.
  start = clock::now() - adding;
  e.fitted_steps = static_cast<long>(fitted);
  const nexting::eval::offline_solution<float> optimum = accumulator.template solve_and_release<float>();
  e.ridge = optimum.ridge;
  e.seconds_optimum = std::chrono::duration<double>(clock::now() - start).count();

  // The optimum's predictions v*_t = φ_tᵀθ*, through the same verifier as TD(λ).
  start = clock::now();
  nexting::eval::learning_curve<Scalar> optimal_curves = make_gvf_curves<Scalar>(questions);
  const Eigen::MatrixXf theta_t = optimum.weights.transpose();  // P×n: feature j's weights contiguous
  using vector = typename nexting::learner_bank<Scalar>::vector;
  vector v(static_cast<Eigen::Index>(p)), cumulants(static_cast<Eigen::Index>(p)), next_gammas;
  std::vector<double> optimal_light(steps + 1), optimal_power(steps + 1);
  Eigen::VectorXd exact(static_cast<Eigen::Index>(p));
  recomputed previous;
  encode(0, now);
  for (std::size_t t = 0; t < steps; ++t) {
    // φ_tᵀθ* changes only where φ changes (10-20% of the active features a step); recomputed in full
    // every 1,000 steps so that rounding cannot accumulate.
    if (t % 1000 == 0) {
      exact.setZero();
      for (auto j : now.phi) exact += theta_t.col(j).template cast<double>();
    } else {
      for (auto j : now.phi)
        if (!previous.phi.contains(j)) exact += theta_t.col(j).template cast<double>();
      for (auto j : previous.phi)
        if (!now.phi.contains(j)) exact -= theta_t.col(j).template cast<double>();
    }
    v = exact.cast<Scalar>();
    optimal_light[t] = static_cast<double>(v[light_8s]);
    optimal_power[t] = static_cast<double>(v[cb::power_gvf]);
    encode(t + 1, next);
    evaluate_at(t + 1, next);
    cumulants = r.cast<Scalar>();
    next_gammas = g.cast<Scalar>();
    optimal_curves.step(v, cumulants, next_gammas);
    std::swap(previous, now);
    std::swap(now, next);
  }
  e.seconds_replay = std::chrono::duration<double>(clock::now() - start).count();

  // The report's numbers: the last 30 minutes (or as many whole windows as the run has, but the first).
  const auto& td_curves = online.curves();
  const std::size_t windows = std::min(td_curves.window_count(), optimal_curves.window_count());
  const std::size_t span_windows = std::min<std::size_t>(6, windows > 1 ? windows - 1 : windows);
  if (span_windows > 0) {
    const std::uint64_t span = span_windows * curve_window;
    e.final_span_minutes = static_cast<double>(span) * 0.1 / 60.0;
    const Eigen::VectorXd td = td_curves.final_normalised_rmse(span), opt = optimal_curves.final_normalised_rmse(span);
    const Eigen::VectorXd other = online.comparison_curves().final_normalised_rmse(span);
    e.light_td = td[light_8s];
    e.light_optimal = opt[light_8s];
    e.light_td0 = other[0];
    e.light_td1 = other[1];
    e.light_bias = other[2];
    std::vector<double> ratios;
    for (std::size_t i = 0; i < cb::paper_gvf_count; ++i)
      if (opt[static_cast<Eigen::Index>(i)] > 1e-6) ratios.push_back(td[static_cast<Eigen::Index>(i)] / opt[static_cast<Eigen::Index>(i)]);
    e.ratio_count = static_cast<long>(ratios.size());
    e.ratio_median = quantile(ratios, 0.5);
    e.ratio_p90 = quantile(ratios, 0.9);
  }
  // Divergence: a non-finite weight, or an error that has grown: the median normalised RMSE of the last
  // third of the windows is more than twice that of the middle third, and above 0.01 (1% of the range).
  // Medians, because rare events (a cooling stop, a feature first seen late) make single windows spike
  // and then recover, which is not divergence.
  const auto rmse = td_curves.normalised_rmse();
  const auto median_of = [](Eigen::VectorXd values) {
    std::sort(values.data(), values.data() + values.size());
    return values.size() ? values[values.size() / 2] : 0.0;
  };
  for (std::size_t i = 0; i < cb::paper_gvf_count; ++i) {
    const bool finite = bank.weights(i).allFinite();
    bool growing = false;
    if (td_curves.window_count() >= 3) {
      const auto third = static_cast<Eigen::Index>(td_curves.window_count() / 3);
      const Eigen::VectorXd column = rmse.col(static_cast<Eigen::Index>(i));
      const double middle = median_of(column.segment(third, third)), last = median_of(column.tail(third));
      growing = last > 2.0 * middle && last > 0.01;
    }
    e.non_finite_weights += !finite;
    e.growing += growing;
    e.diverged += !finite || growing;
  }

  // The series of figures 2-5.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto defined = [&](std::size_t i, std::size_t t) { return t < tails.defined_until[i]; };
  std::vector<double> light_returns((steps + 1) * 2, nan), light_predictions((steps + 1) * 2, nan),
      power((steps + 1) * 5, nan);
  for (std::size_t t = 0; t < steps; ++t) {
    if (defined(light_2s, t)) light_returns[2 * t] = return_light_2s[t];
    if (defined(light_8s, t)) light_returns[2 * t + 1] = return_light_8s[t];
    light_predictions[2 * t] = online.td_light()[t];
    light_predictions[2 * t + 1] = optimal_light[t];
    power[5 * t] = power_cumulant[t];
    power[5 * t + 1] = power_gamma[t];
    if (defined(cb::power_gvf, t)) power[5 * t + 2] = return_power[t];
    power[5 * t + 3] = online.td_power()[t];
    power[5 * t + 4] = optimal_power[t];
  }
  const std::size_t rows = steps + 1;
  nexting::io::write_npy((analysis_dir / "light0.npy").string(), light, {rows});
  nexting::io::write_npy((analysis_dir / "light0_returns.npy").string(), light_returns, {rows, 2});
  nexting::io::write_npy((analysis_dir / "light0_8s_predictions.npy").string(), light_predictions, {rows, 2});
  nexting::io::write_npy((analysis_dir / "power_series.npy").string(), power, {rows, 5});
  // Figure 4, left: TD(λ), the optimum, TD(0), TD(1), bias-only, per window.
  std::vector<double> light_curves(windows * 5);
  const auto td_rmse = td_curves.normalised_rmse(), opt_rmse = optimal_curves.normalised_rmse();
  const auto other_rmse = online.comparison_curves().normalised_rmse();
  for (std::size_t w = 0; w < windows; ++w) {
    const auto row = static_cast<Eigen::Index>(w);
    light_curves[5 * w] = td_rmse(row, light_8s);
    light_curves[5 * w + 1] = opt_rmse(row, light_8s);
    for (Eigen::Index k = 0; k < 3; ++k) light_curves[5 * w + 2 + static_cast<std::size_t>(k)] = other_rmse(row, k);
  }
  nexting::io::write_npy((analysis_dir / "light0_8s_curves.npy").string(), light_curves, {windows, 5});
  const nlohmann::json names = {"TD(lambda), lambda = 0.9", "offline optimum", "TD(0)", "TD(1)", "bias only"};
  write_file_atomically(analysis_dir / "light0_8s_curve_names.json", names.dump() + "\n");
  return e;
}

}  // namespace critterbot_nexting

namespace critterbot_nexting {

inline std::string format_number(double value, const char* format = "%.4f") {
  if (!std::isfinite(value)) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

/// The evaluation as text: the summary's section and the table of report.md.
inline std::string format_evaluation(const evaluation& e, bool markdown) {
  std::string out;
  const auto line = [&](const std::string& what, const std::string& value) {
    out += markdown ? "| " + what + " | " + value + " |\n" : "    " + what + ": " + value + "\n";
  };
  if (markdown) out += "| measure | value |\n| --- | --- |\n";
  const std::string span = format_number(e.final_span_minutes, "%.0f") + " min";
  line("8-s Light0, TD(lambda) normalised RMSE, last " + span, format_number(e.light_td));
  line("8-s Light0, offline-optimal normalised RMSE, last " + span, format_number(e.light_optimal));
  line("8-s Light0, TD(lambda) / optimal", format_number(e.light_td / e.light_optimal, "%.3f"));
  line("8-s Light0, TD(0) / TD(1) / bias-only normalised RMSE",
       format_number(e.light_td0) + " / " + format_number(e.light_td1) + " / " + format_number(e.light_bias));
  line("TD(lambda) / optimal over the 2160 GVFs: median (90th percentile)",
       format_number(e.ratio_median, "%.3f") + " (" + format_number(e.ratio_p90, "%.3f") + "), over " +
           std::to_string(e.ratio_count) + " GVFs with a nonzero optimal error");
  line("GVFs that diverge (non-finite weight, or error growing through the run)",
       std::to_string(e.diverged) + " (" + std::to_string(e.non_finite_weights) + " non-finite, " +
           std::to_string(e.growing) + " growing)");
  line("offline optimum: steps fitted, ridge", std::to_string(e.fitted_steps) + " of " + std::to_string(e.steps) +
                                                  ", ridge " + format_number(e.ridge, "%.3g"));
  line("evaluation time: returns / optimum / replay", format_number(e.seconds_returns, "%.1f s") + " / " +
                                                          format_number(e.seconds_optimum, "%.1f s") + " / " +
                                                          format_number(e.seconds_replay, "%.1f s"));
  return out;
}

/// analysis/summary.json: the evaluation's numbers for scripts.
inline void write_evaluation_json(const std::filesystem::path& path, const evaluation& e) {
  // A number that is not finite (no window was evaluated) is null, as JSON has no NaN.
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  const nlohmann::ordered_json j = {
      {"steps", e.steps},
      {"fitted_steps", e.fitted_steps},
      {"ridge", num(e.ridge)},
      {"final_span_minutes", num(e.final_span_minutes)},
      {"light_8s",
       {{"td_lambda", num(e.light_td)},
        {"optimal", num(e.light_optimal)},
        {"td0", num(e.light_td0)},
        {"td1", num(e.light_td1)},
        {"bias", num(e.light_bias)}}},
      {"ratio_median", num(e.ratio_median)},
      {"ratio_p90", num(e.ratio_p90)},
      {"ratio_count", e.ratio_count},
      {"diverged", e.diverged},
      {"non_finite_weights", e.non_finite_weights},
      {"growing", e.growing},
      {"seconds", {{"returns", num(e.seconds_returns)}, {"optimum", num(e.seconds_optimum)}, {"replay", num(e.seconds_replay)}}}};
  write_file_atomically(path, j.dump() + "\n");
}

/// report.md in the run folder: the table and the figures.
inline void write_report(const std::filesystem::path& folder, const evaluation& e, const std::string& run_summary,
                         bool figures) {
  std::ostringstream md;
  md << "# Nexting run: evaluation\n\n"
     << "Normalised RMSE is the RMSE of a prediction against its return, times (1 - gamma), over the "
        "steps where the return is defined to 1e-3 of the signal range. The offline optimum is equation 5 "
        "fitted to the whole run.\n\n"
     << format_evaluation(e, true) << "\n";
  if (figures)
    md << "![Fig. 2: light returns and 8-s predictions](fig2_light_returns.png)\n\n"
       << "![Fig. 3: average over loops, aligned on light saturation](fig3_light_onsets.png)\n\n"
       << "![Fig. 4: learning curves](fig4_learning_curves.png)\n\n"
       << "![Fig. 5: power prediction with state-dependent gamma](fig5_power.png)\n\n";
  md << "## Run\n\n```\n" << run_summary << "```\n";
  write_file_atomically(folder / "report.md", md.str());
}

}  // namespace critterbot_nexting
